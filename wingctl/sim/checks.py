"""Checks on :func:`wingctl.simulate` runs, before and after: nothing silently wrong.

Before the run (:func:`check_inputs`), from the blocks' declarations:

- every loop input that feeds a block input with declared ``bounds`` is
  checked against them (the wing's |alpha| <= pi/2: angles are radians; the
  actuator's command within [P_min, P_max]: the tube stiffness fit is only
  known there);
- NaN samples (dropouts) in a droppable input are refused if they would reach
  a block input that cannot take a missing sample (a PI controller built
  without its dropout fallback).

After the run (:func:`run_checks`), every block's own checks
(``BlockModel.checks``) see a :class:`~wingctl.sim.findings.BlockView` of the
run and return findings: the observer's covariance must stay positive
definite and its estimates in range, the lift inversion reports a reference
the wing could not reach (saturation).  Warnings are issued, errors raised;
every finding's data is kept on the response.
"""

from __future__ import annotations

import math
import warnings

import casadi as ca
import numpy as np

from ..blocks.signals import LazyMapping
from ..errors import ParameterError, SimulationError
from ..system.compose import LoopModel
from .findings import BlockView

__all__ = ["check_inputs", "run_checks"]


def check_inputs(lm: LoopModel, t: np.ndarray, U: np.ndarray, M: np.ndarray) -> None:
    """Refuse inputs the loop's blocks declare invalid (see the module notes).

    Parameters
    ----------
    lm : LoopModel
        The loop.
    t : ndarray
        Time grid, s.
    U : ndarray (ninputs, len(t))
        Inputs in the loop's input order (NaN allowed in droppable inputs).
    M : ndarray (nmasks, len(t))
        Validity of the droppable inputs' samples.

    Raises
    ------
    ParameterError
        An input outside a block's declared range, or dropouts that reach a block
        input which cannot take them.
    """
    sysm = lm.system
    Im = np.asarray(sysm.input_map)
    row = 0
    for b, sub in enumerate(sysm.syslist):
        for sig in lm.blocks[b].inputs:
            if sig.bounds is not None:
                for q in np.flatnonzero(Im[row]):
                    _check_bounds(sysm.input_labels[q], sig, t, U[q], sub.name)
            row += 1
    for where, valid in lm.unmasked_feeds:
        fn = ca.Function("valid", [lm.m], [valid])
        v = np.array(fn.map(M.shape[1])(M)).ravel() if M.size else np.ones(1)
        if np.any(v == 0):
            k = int(np.flatnonzero(v == 0)[0])
            block = where.split(".")[0]
            raise ParameterError(
                f"input {lm.droppable[0]!r} has NaN samples (sensor dropouts, first at t = "
                f"{t[k]:g} s) that reach {where}, which cannot take a missing sample: block "
                f"{block!r} has no dropout fallback (build a PI controller with "
                "pi_controller(..., dropout_fallback=True) and feed it theta_hat)"
            )


def _check_bounds(label: str, sig, t: np.ndarray, u: np.ndarray, block: str) -> None:
    lo, hi = sig.bounds
    bad = np.flatnonzero((u < lo) | (u > hi))
    if not bad.size:
        return
    k = int(bad[0])
    v = float(u[k])
    text = sig.bounds_text or f"the valid range [{lo:.6g}, {hi:.6g}] {sig.unit}"
    note = sig.bounds_note
    if sig.unit == "rad":
        note += f": {v!r} deg would be {math.radians(v):.4g} rad"
    raise ParameterError(
        f"input {label} = {v!r} {sig.unit} at t = {t[k]:g} s is outside {text} "
        f"({block}.{sig.name}{'; ' + note if note else ''})"
    )


def _direct_sources(lm: LoopModel) -> dict[str, tuple[str, int]]:
    """Block signals that are a loop input or output: ``{"block.signal": ("u" or "y",
    row)}``, from the connection maps (:meth:`LoopModel.derived` keeps it)."""
    sysm = lm.system
    Im, Cm, Om = (np.asarray(a) for a in (sysm.input_map, sysm.connect_map, sysm.output_map))
    n_out = Cm.shape[1]
    outs = [f"{s.name}.{o}" for s in sysm.syslist for o in s.output_labels]
    ins = [f"{s.name}.{i}" for s in sysm.syslist for i in s.input_labels]
    direct: dict[str, tuple[str, int]] = {}
    # block outputs that are loop outputs
    for r in range(Om.shape[0]):
        nz = np.flatnonzero(Om[r])
        if nz.size == 1 and Om[r, nz[0]] == 1.0 and nz[0] < n_out:
            direct.setdefault(outs[nz[0]], ("y", r))
    # block inputs fed by one loop input or by one block output already known
    for r, name in enumerate(ins):
        src_u, src_y = np.flatnonzero(Im[r]), np.flatnonzero(Cm[r])
        if src_u.size == 1 and src_y.size == 0 and Im[r, src_u[0]] == 1.0:
            direct[name] = ("u", int(src_u[0]))
        elif src_y.size == 1 and src_u.size == 0 and Cm[r, src_y[0]] == 1.0:
            if outs[src_y[0]] in direct:
                direct[name] = direct[outs[src_y[0]]]
    return direct


def _rows(signals) -> np.ndarray:
    """A response's signals (python-control's ``NamedSignal``) as a plain 2-D array: its
    rows are then plain views, not named signals built on every access (0.6 of the
    checks' 1.5 ms on the paper's gusts)."""
    return np.atleast_2d(np.asarray(signals))


class _Signals:
    """Every block output and input along a run, each found the cheapest way on first use.

    A block signal that is a loop input or a loop output is read from the response; only
    the others need the loop's signal function evaluated at every sample (done once).
    """

    def __init__(self, lm: LoopModel, resp, X, U, M, p, evaluate=None) -> None:
        self.lm, self.args, self.evaluate = lm, (X, U, M, p), evaluate
        self._all: dict | None = None
        rows = {"u": _rows(resp.inputs), "y": _rows(resp.outputs)}
        src = lm.derived("direct_sources", _direct_sources)
        self._direct = {name: rows[kind][r] for name, (kind, r) in src.items()}

    def get(self, name: str) -> np.ndarray:
        """A block signal ``"block.signal"`` along the run."""
        if name in self._direct:
            return self._direct[name]
        return self.all()[name]

    def all(self) -> dict:
        if self._all is None:
            lm = self.lm
            if self.evaluate is not None:
                S = self.evaluate(*self.args)
            else:
                S = np.asarray(lm.function("signals")(*self.args))
            self._all = dict(zip(lm.signal_names, S, strict=True))
        return self._all


def run_checks(lm: LoopModel, resp, X, U_clean, M, p, evaluate=None) -> list:
    """Run every block's checks on a finished run; issue warnings, raise errors.

    Returns
    -------
    list of Finding
        Everything the checks found (information included).

    Raises
    ------
    SimulationError
        A check found an error.
    """
    t = np.asarray(resp.time, float)
    sig = _Signals(lm, resp, X, U_clean, M, p, evaluate)
    loop_named = dict(zip(resp.input_labels, _rows(resp.inputs), strict=True))
    for k, row in zip(resp.output_labels, _rows(resp.outputs), strict=True):
        loop_named.setdefault(k, row)
    n_out = sum(len(bm.outputs) for bm in lm.blocks)
    shorts = [k.split(".", 1)[1] for k in lm.signal_names[:n_out]]
    unique = {
        short: full
        for short, full in zip(shorts, lm.signal_names[:n_out], strict=True)
        if shorts.count(short) == 1
    }

    def loop_signal(key):
        if key in loop_named:
            return loop_named[key]
        return sig.get(unique.get(key, key))

    loop_keys = list(dict.fromkeys([*loop_named, *unique, *lm.signal_names]))
    findings = []
    for b, bm in enumerate(lm.blocks):
        if not bm.checks:
            continue
        name = lm.names[b]
        a, c = lm.state_slices[b]
        view = BlockView(
            model=bm,
            t=t,
            states=dict(zip(bm.state_names, X[a:c], strict=True)),
            inputs=LazyMapping(bm.input_names, lambda i, name=name: sig.get(f"{name}.{i}")),
            outputs=LazyMapping(bm.output_names, lambda o, name=name: sig.get(f"{name}.{o}")),
            loop_signals=LazyMapping(loop_keys, loop_signal),
        )
        for check in bm.checks:
            findings += check(view)
    for f in findings:
        if f.kind == "error":
            raise SimulationError(f.message, float(t[-1]), resp.sysname or "system")
        if f.kind == "warning":
            warnings.warn(f.message, f.category, stacklevel=3)
    return findings
