"""States of a whole loop, asked from its parts: the default start and the steady state.

:func:`default_state` concatenates each block's default initial state (zeros,
except the observer's covariance at P0).

:func:`trim_state` finds the loop's steady state for constant inputs in three
steps, each asked of the blocks:

1. *Hints.*  A block that knows where the loop settles says so: the lift
   inversion gives the pressure a lift controller settles at (the trim, or the
   saturated steady state, :func:`wingctl.model.statics.controlled_steady_state`);
   a pressure hold gives its pressure.
2. *Rest states, in signal order.*  Each block places itself at rest given
   its inputs (``BlockModel.rest``): the actuator at its command, the wing at
   its equilibrium curvature, the observer at the estimate that explains the
   measurement with its steady (Riccati) covariance, the integrator where it
   holds the hinted command.  Feedback is broken by the hints.
3. *Newton.*  The result is polished with Newton's method on the whole
   loop's ``dx/dt = 0`` with its exact (automatic-differentiation) Jacobian.
   For the paper's loop steps 1-2 are exact and Newton has nothing to do; for a
   loop whose observer believes in another wing than the plant (the Monte
   Carlo study) the estimate is biased at rest and Newton finds the coupled
   steady state.
"""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca
import control as ct
import numpy as np

from ..errors import OperatingPointError
from .compose import LoopModel, loop_model

__all__ = ["default_state", "loop_inputs", "newton", "steady_state_sensitivity", "trim_state"]


def default_state(loop: ct.InterconnectedSystem) -> np.ndarray:
    """The loop's default initial state: each block's own default, in state order."""
    parts = [np.asarray(s.default_state(), float) for s in loop.syslist if s.nstates]
    return np.concatenate(parts) if parts else np.zeros(0)


def loop_inputs(loop, u0) -> np.ndarray:
    """Loop inputs as a vector from a mapping by name (missing ``*_noise`` inputs are 0)."""
    if isinstance(u0, Mapping):
        unknown = [k for k in u0 if k not in loop.input_labels]
        if unknown:
            raise ValueError(
                f"unknown input(s) {unknown}; the loop's inputs are {loop.input_labels}"
            )
        missing = [k for k in loop.input_labels if k not in u0 and not k.endswith("_noise")]
        if missing:
            raise ValueError(f"missing input(s) {missing} for the steady state")
        return np.array([float(u0.get(k, 0.0)) for k in loop.input_labels])
    u = np.asarray(u0, dtype=float).ravel()
    if u.size != loop.ninputs:
        raise ValueError(f"{u.size} inputs for {loop.ninputs} ({loop.input_labels})")
    return u


def _sources(lm: LoopModel, b: int):
    """For each input of block b: list of (kind, index, weight); kind 'y' or 'u'."""
    sysm = lm.system
    Cm, Im = np.asarray(sysm.connect_map), np.asarray(sysm.input_map)
    off = int(np.sum([s.ninputs for s in sysm.syslist[:b]]))
    out = []
    for k in range(sysm.syslist[b].ninputs):
        r = off + k
        src = [("y", int(j), float(Cm[r, j])) for j in np.flatnonzero(Cm[r])]
        src += [("u", int(q), float(Im[r, q])) for q in np.flatnonzero(Im[r])]
        out.append(src)
    return out


def _propagate(lm: LoopModel, u: np.ndarray, hints: dict) -> np.ndarray:
    sysm = lm.system
    subs = sysm.syslist
    out_off = np.cumsum([0] + [s.noutputs for s in subs]).tolist()
    out_name = [(b, o) for b, s in enumerate(subs) for o in s.output_labels]
    y = [None] * out_off[-1]
    x = np.zeros(lm.nstates)
    done: set[int] = set()
    srcs = [_sources(lm, b) for b in range(len(subs))]

    def value(kind, i, allow_hint):
        if kind == "u":
            return u[i]
        if y[i] is not None:
            return y[i]
        if allow_hint:
            return hints.get(out_name[i][1])
        return None

    for allow_hint in (False, True) * len(subs):
        progress = False
        for b, sub in enumerate(subs):
            if b in done:
                continue
            vals = []
            for src in srcs[b]:
                v = 0.0
                for kind, i, w in src:
                    val = value(kind, i, allow_hint)
                    if val is None:
                        v = None
                        break
                    v += w * val
                if v is None:
                    break
                vals.append(v)
            if len(vals) < sub.ninputs:
                continue
            bm = lm.blocks[b]
            inputs = dict(zip(bm.input_names, vals, strict=True))
            outs = {o: hints[o] for o in bm.output_names if o in hints}
            a, c = lm.state_slices[b]
            if bm.states:
                if bm.rest is None:
                    raise OperatingPointError(
                        f"block {sub.name!r} has no rest state (BlockModel.rest) for a trim"
                    )
                x[a:c] = np.asarray(bm.rest(inputs, outs), dtype=float)
            uu = np.array([0.0 if v != v else v for v in vals])
            mm = np.array([0.0 if inputs[i] != inputs[i] else 1.0 for i in bm.droppable])
            yb = np.array(bm.functions()(x[a:c], uu, mm, bm.param_values)[1]).ravel()
            for k in range(sub.noutputs):
                y[out_off[b] + k] = float(yb[k])
            done.add(b)
            progress = True
        if len(done) == len(subs):
            return x
        if not progress and allow_hint:
            break
    missing = [subs[b].name for b in range(len(subs)) if b not in done]
    raise OperatingPointError(
        f"no steady state: the inputs of {missing} could not be resolved (the loop has "
        "feedback that no block's steady-state hint breaks)"
    )


def newton(
    lm: LoopModel,
    x0: np.ndarray,
    u: np.ndarray,
    p: np.ndarray | None = None,
    *,
    tol: float = 1e-10,
    max_iter: int = 50,
) -> np.ndarray:
    """Solve the loop's ``dx/dt = 0`` by Newton's method from ``x0``.

    The residual is scaled by each state's typical magnitude; the iteration stops
    when the scaled step is below ``tol``.  Where that never happens within
    ``max_iter`` steps, the first iterate whose step was below ``tol`` relative to
    the larger of each state's typical magnitude and its value is returned: a
    covariance entry far above its typical size is resolved to its own rounding,
    not to that of its scale (an observer of seven states; docs/paper-notes.md H10).

    Raises
    ------
    OperatingPointError
        No convergence, with the scaled residual.
    """
    fj = lm.numeric("fjac")
    m = np.ones(lm.m.numel())
    p = lm.p0 if p is None else p
    scale = lm.scales
    x = np.asarray(x0, dtype=float).copy()
    f, J = fj(x, u, m, p)
    f = f.ravel()
    r0 = float(np.max(np.abs(f / scale))) if f.size else 0.0
    if r0 <= 1e-12:
        return x
    res = r0
    settled = None
    for _ in range(max_iter):
        try:
            dx = np.linalg.solve(J, -f)
        except np.linalg.LinAlgError:
            dx = np.linalg.lstsq(J, -f, rcond=None)[0]
        x = x + dx
        f, J = fj(x, u, m, p)
        f = f.ravel()
        res = float(np.max(np.abs(f / scale)))
        if not np.isfinite(res):
            break
        if np.max(np.abs(dx) / scale) < tol or res <= 1e-12:
            return x
        if settled is None and np.max(np.abs(dx) / np.maximum(scale, np.abs(x))) < tol:
            settled = x
    if settled is not None:
        return settled
    raise OperatingPointError(
        f"Newton found no steady state of {lm.system.name!r} (scaled residual {res:.3g} "
        f"after {max_iter} iterations, from {r0:.3g})",
        residual=res,
    )


def trim_state(
    loop: ct.InterconnectedSystem,
    u0,
    *,
    params: np.ndarray | None = None,
    model: LoopModel | None = None,
) -> np.ndarray:
    """The loop's steady state for constant inputs (see the module notes).

    Parameters
    ----------
    loop : control.InterconnectedSystem
        A loop of wingctl blocks (e.g. :func:`wingctl.closed_loop`).
    u0 : mapping or array_like
        The constant inputs, by name (``*_noise`` default to 0) or as a vector.
    params : ndarray, optional
        The loop's parameter vector, if some blocks' parameters were changed
        (:meth:`LoopModel.params_for`); the hints and rest states then come from the
        blocks' own parameters and Newton moves them to these.
    model : LoopModel, optional
        ``loop_model(loop)``, if already built.

    Returns
    -------
    ndarray
        The state, in ``loop.state_labels`` order.

    Raises
    ------
    OperatingPointError
        When no steady state is found.
    """
    lm = loop_model(loop) if model is None else model
    u = loop_inputs(loop, u0)
    named = dict(zip(loop.input_labels, u.tolist(), strict=True))
    hints: dict = {}
    for bm in lm.blocks:
        h = bm.info.get("steady_hint")
        if h is not None:
            hints.update(h(named))
    x = _propagate(lm, u, hints)
    if not np.all(np.isfinite(x)):
        raise OperatingPointError(f"steady state of {loop.name!r} is not finite: {x}")
    return newton(lm, x, u, params)


def steady_state_sensitivity(
    lm: LoopModel, x: np.ndarray, u: np.ndarray, p: np.ndarray | None = None
) -> np.ndarray:
    """How a steady state moves with the parameters: dx*/dp = -A^-1 df/dp at (x, u, p).

    The implicit function theorem on f(x*(p), u, p) = 0, with the exact Jacobians of
    automatic differentiation; ``x + S @ (p' - p)`` is the first-order steady state
    at the parameters p', the start Newton needs for a plant away from the nominal
    one (the Monte Carlo study).

    Parameters
    ----------
    lm : LoopModel
        The loop's equations.
    x : ndarray
        A steady state at (u, p), in state order.
    u : ndarray
        The constant loop inputs.
    p : ndarray, optional
        The parameter vector (default the blocks' own).

    Returns
    -------
    ndarray (nstates, nparams)
        The sensitivity, state units per parameter unit.

    Raises
    ------
    OperatingPointError
        When A is singular there (the steady state does not move smoothly).
    """
    p = lm.p0 if p is None else np.asarray(p, float)
    A, Fp = lm.numeric("fpjac")(x, u, np.ones(lm.m.numel()), p)
    try:
        return -np.linalg.solve(A, Fp)
    except np.linalg.LinAlgError:
        raise OperatingPointError(
            f"the steady state of {lm.system.name!r} does not move smoothly with the "
            "parameters there (its Jacobian is singular)"
        ) from None


def symbolic_jacobians(lm: LoopModel) -> ca.Function:
    """``(x, u, m, p) -> (A, B, C, D)``: the loop's exact Jacobians (for analysis)."""
    return lm.function("jac")
