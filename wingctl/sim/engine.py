"""The compiled simulation path: any loop of blocks, integrated on its input grid.

:class:`Simulator` takes a loop's composed equations (:func:`wingctl.system.loop_model`)
and builds, with CasADi, the functions that advance the state over a *group*
of input samples:

- Inputs are linear between samples.  Within a group of G intervals (G = 16 by
  default) the input is the exact piecewise-linear interpolant of its G + 1
  samples; the integrator's time is tau = (t - t_group) / h, one unit per
  sample, so the state is returned exactly at every sample time.
- Where every input is affine over 256 intervals (a constant, a ramp: see
  :mod:`.samples`), those 256 form one *affine* group, whose right-hand side needs
  only the group's end samples.  A group is a solver restart, and the solver's
  floor is about two steps per group: on the paper's 60 s of steps this cuts the
  steps from 962 to 528 and the time by a third (benchmarks/run.py).
- Groups end where an input *jumps*: a sample whose second difference exceeds
  1e-3 of the input's range (e-skin noise samples, step edges), a change of a
  validity mask (a dropout starts or ends), or a change of the sample spacing.
  Around a jump the run is integrated one interval per group, so every step ends
  on the jump sample and no step straddles it: the solver restarts there and
  the jump costs no accuracy.  The masks are therefore constant within a group.
- The integrator is RODAS4 (:mod:`.rodas`: a 6-stage, stiffly accurate, L-stable
  Rosenbrock method of order 4 with an embedded order-3 error estimate, in C with a
  sparse LU generated for the Jacobian's pattern; a one-step method restarts at a jump
  for free) calling the loop's generated right-hand side and Jacobian.
  ``solver="rosenbrock"`` runs CasADi's 8-stage Rosenbrock method of order 5 and
  ``solver="cvodes"`` SUNDIALS CVODES (docs/architecture.md; the README times them).
- A batch function integrates a chain of groups in one call; it is C compiled
  once per loop structure (:mod:`.compiler`): RODAS4 with the loop's generated
  right-hand side (:mod:`.rodas`), or CasADi's integrator chained by
  ``mapaccum`` (:mod:`.group_function`).  The block parameters and the state
  scaling are run-time arguments, so one compiled loop serves every parameter
  set (Monte Carlo) and tolerance scaling.

The first Simulator of a process asks glibc to keep 16 MiB of freed heap
(:mod:`.memory`): without it a 60 s run spends a third of its time faulting in
the pages of its arrays.

States are integrated scaled by their typical magnitudes (the blocks'
declarations), with ``abstol = reltol = rtol`` on the scaled states, i.e.
``atol_i = rtol * scale_i`` on the physical ones.

A failed integration (no step meets the tolerance within :data:`MAX_STEPS` steps
of one sample interval, or a derivative is not finite) is a
:class:`~wingctl.errors.SimulationError` naming the time span of the failed call.
The compiled functions report it by their return code only, which is read after
every call.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from ..errors import SimulationError
from ..system.compose import LoopModel
from .batch_call import BatchCall
from .compiler import compile_functions, compiler
from .group_function import (
    MAX_STEPS,
    batch_function,
    controls_per_group,
    packed_parameters,
    padding_controls,
)
from .memory import keep_heap_pad
from .rodas import rodas_unit
from .samples import (
    JUMP_TOL,
    affine_kinks,
    batch_calls,
    interval_masks,
    jump_samples,
    masks_of,
    sample_groups,
)

__all__ = [
    "DEFAULT_SOLVER",
    "JUMP_TOL",
    "MAX_STEPS",
    "SOLVERS",
    "Simulator",
    "Trajectory",
    "jump_samples",
    "masks_of",
]

#: The integrators of the compiled path (module notes), the default first.
SOLVERS = ("rodas4", "rosenbrock", "cvodes")

#: The default integrator.
DEFAULT_SOLVER = SOLVERS[0]

#: Groups integrated by one call of a compiled batch function (per shape: size, affine).
_BATCH = {(1, False): 64, (256, True): 2}
_BATCH_DEFAULT = 16

#: Sizes of the affine groups (module notes), in intervals.
_AFFINE = (256,)

#: Samples per call of the compiled output and signal functions.
_EVAL_BATCH = 256

#: A state beyond this many times its typical size means the run diverged.
DIVERGENCE_BOUND = 1e9


@dataclass
class Trajectory:
    """A run of the compiled path: states, outputs and their validity at every sample.

    Attributes
    ----------
    states : ndarray (nstates, N+1)
    outputs : ndarray (noutputs, N+1)
        The loop's outputs (a missing output's value is meaningless where ``valid`` is 0).
    valid : ndarray (noutputs, N+1)
        1 where the output is defined, 0 where a dropped sample makes it missing.
    stats : dict
        ``groups`` integrated (``affine_groups`` of them affine), batch ``calls``,
        ``compiled``.
    """

    states: np.ndarray
    outputs: np.ndarray
    valid: np.ndarray
    stats: dict


class _Request:
    """The compiled functions a Simulator asks for; two requests are equal when the loops'
    equations (CasADi's serialisation of them) and the options are, whatever the objects."""

    def __init__(
        self, model: LoopModel, rtol: float, solver: str, keys: list[tuple[int, bool]], compile
    ) -> None:
        m = model
        f = ca.Function("key", [m.x, m.u, m.m, m.p], [m.dx, m.y, m.y_valid, m.signals])
        digest = hashlib.sha256(f.serialize().encode()).hexdigest()
        self.key = (digest, rtol, solver, tuple(keys), bool(compile))
        self.model: LoopModel | None = model
        self.rtol, self.solver, self.keys, self.compile = rtol, solver, keys, bool(compile)

    def __hash__(self) -> int:
        return hash(self.key)

    def __eq__(self, other) -> bool:
        return isinstance(other, _Request) and self.key == other.key


@lru_cache(maxsize=32)
def _functions(req: _Request) -> tuple[list[ca.Function], bool]:
    """The batch functions of a request and the output function, compiled (a memo: a study
    that builds many loops of one structure, e.g. a report's 43, generates the C once per
    process; the disk cache already spares the compiler)."""
    model, req.model = req.model, None  # the memo keeps the key, not the first loop
    sizes = [_BATCH.get(key, _BATCH_DEFAULT) for key in req.keys]
    signals = model.function("signals").map("signals_batch", "serial", _EVAL_BATCH, [3], [])
    solver = req.solver
    if solver == "rodas4":
        if req.compile and compiler() is not None:
            unit = rodas_unit(model, req.keys, sizes, req.rtol)
            fns, compiled = compile_functions([signals], "wingctl_loop", [unit])
            return fns[1:] + fns[:1], compiled
        solver = "rosenbrock"  # no C compiler: CasADi's, in its virtual machine
    fns = [
        batch_function(model, G, affine, req.rtol, solver, size)
        for (G, affine), size in zip(req.keys, sizes, strict=True)
    ]
    fns.append(signals)
    if req.compile and solver == "rosenbrock":
        return compile_functions(fns, "wingctl_loop")
    return fns, False


class Simulator:
    """A loop compiled for simulation (see the module notes).

    Parameters
    ----------
    model : LoopModel
        The loop's composed equations.
    rtol : float
        Relative tolerance (and absolute tolerance on the scaled states).
    solver : {"rodas4", "rosenbrock", "cvodes"}
        The integrator (module notes).  ``cvodes`` runs in CasADi's virtual machine
        (SUNDIALS cannot be generated as C); ``rodas4`` exists only as C, and
        without a C compiler runs as ``rosenbrock`` in the virtual machine.
    group : int
        Intervals per group where the inputs are smooth.
    compile : bool
        Generate and compile C (default; falls back to CasADi's virtual machine when
        there is no C compiler).

    Attributes
    ----------
    compiled : bool
        Whether the integration runs as compiled C.
    method : str
        The integrator that runs (``rosenbrock`` for ``rodas4`` without a compiler).
    """

    def __init__(
        self,
        model: LoopModel,
        *,
        rtol: float = 1e-6,
        solver: str = DEFAULT_SOLVER,
        group: int = 16,
        compile: bool = True,
    ) -> None:
        if solver not in SOLVERS:
            names = ", ".join(map(repr, SOLVERS))
            raise ValueError(f"solver must be one of {names}, got {solver!r}")
        if not (math.isfinite(rtol) and 1e-14 <= rtol <= 1e-2):
            raise ValueError(f"rtol = {rtol!r} is outside its valid range [1e-14, 1e-2]")
        if isinstance(group, bool) or not isinstance(group, int) or not 1 <= group <= 256:
            raise ValueError(f"group = {group!r} must be an integer in [1, 256]")
        keep_heap_pad()  # a run's arrays reuse the last run's pages (see .memory)
        self.model = model
        self.rtol = float(rtol)
        self.solver = solver
        self.n = model.nstates
        self.nu = int(model.u.numel())
        self.nm = int(model.m.numel())
        shapes = sorted({1, max(1, group // 4), group})
        keys = [(G, False) for G in shapes] + [(G, True) for G in _AFFINE if G > group]
        loaded, self.compiled = _functions(_Request(model, self.rtol, solver, keys, compile))
        fallback = solver == "rodas4" and not self.compiled
        self.method = "rosenbrock (rodas4 needs a C compiler)" if fallback else solver
        ny = int(model.y.numel())
        self._shapes = {
            key: BatchCall(
                key[0],
                f,
                _BATCH.get(key, _BATCH_DEFAULT),
                padding_controls(model, key[0]),
                self.n,
                ny,
            )
            for key, f in zip(keys, loaded[: len(keys)], strict=True)
        }
        self._signals = loaded[len(keys)]
        self.group = group

    # -- construction ----------------------------------------------------------------
    def _n_ctrl(self, G: int) -> int:
        return controls_per_group(self.model, G)

    # -- running ---------------------------------------------------------------------
    def integrate(
        self,
        t: np.ndarray,
        U: np.ndarray,
        M: np.ndarray,
        x0: np.ndarray,
        *,
        params: np.ndarray | None = None,
        scales: np.ndarray | None = None,
        name: str = "system",
        state_labels=None,
    ) -> Trajectory:
        """States and outputs on the grid ``t`` for inputs ``U`` (linear between samples).

        Parameters
        ----------
        t : ndarray (N+1,)
            Strictly increasing sample times, s.
        U : ndarray (ninputs, N+1)
            Input samples (no NaN: see :func:`masks_of`).
        M : ndarray (nmasks, N+1)
            Validity of each sample of the droppable inputs (:func:`masks_of`); an
            interval is valid where both its ends are.
        x0 : ndarray (nstates,)
            Initial state.
        params : ndarray, optional
            The loop's parameter vector (default the blocks' own).
        scales : ndarray, optional
            Typical magnitude of each state (default the blocks' declarations);
            ``atol = rtol * scales``.

        Returns
        -------
        Trajectory
            States, outputs and the outputs' validity at every sample, and counters.

        Raises
        ------
        SimulationError
            The integrator failed (with the time span of the failed call), or a
            state diverged (beyond 1e9 times its typical size, or not finite; with
            the first sample time where one did, the run stopping at the end of the
            batch of groups where the last state did).
        """
        lm = self.model
        p = lm.p0 if params is None else np.asarray(params, dtype=float)
        sig = lm.scales if scales is None else np.asarray(scales, dtype=float)
        pp = packed_parameters(p, sig)
        N = t.size - 1
        M = np.asarray(M, dtype=float).reshape(self.nm, N + 1)
        Mi = interval_masks(M)
        ny = int(lm.y.numel())
        X = np.empty((self.n, N + 1))
        Y = np.empty((ny, N + 1))
        V = np.empty((ny, N + 1))
        X[:, 0] = x0
        y0, v0 = lm.numeric("g")(x0, U[:, 0], M[:, 0], p)
        Y[:, 0], V[:, 0] = np.asarray(y0).ravel(), np.asarray(v0).ravel()
        pw = tuple(G for G, affine in self._shapes if not affine)
        af = tuple(G for G, affine in self._shapes if affine)
        groups = sample_groups(jump_samples(t, U, Mi), pw, affine_kinks(U), af)
        z = np.asarray(x0, dtype=float) / sig
        # every group's controls, one array per shape, built at once (a column per group)
        keys = [g[1:] for g in groups]
        first = np.fromiter((g[0] for g in groups), int, len(groups))
        starts: dict[tuple[int, bool], list[int]] = {}
        for k, key in enumerate(keys):
            starts.setdefault(key, []).append(k)
        ctrl = {
            key: self._controls(t, U, Mi, M, first[ks], self._shapes[key])
            for key, ks in starts.items()
        }
        used = dict.fromkeys(starts, 0)
        calls = 0
        for i, j in batch_calls(keys, {key: s.size for key, s in self._shapes.items()}):
            key = keys[i]
            G, shape, n = key[0], self._shapes[key], j - i
            C = ctrl[key][:, used[key] : used[key] + n]  # the call pads the rest
            used[key] += n
            lo, hi = int(first[i]), int(first[j - 1]) + G  # the batch's intervals
            a, b = lo + 1, hi + 1  # its samples
            try:  # the scaled states, checked and scaled in place after the loop
                z = shape(z, C, pp, n, X[:, a:b], Y[:, a:b], V[:, a:b])
            except RuntimeError as exc:
                raise SimulationError(
                    f"the {self.method} integrator failed between t = {t[lo]:.6g} and "
                    f"{float(t[min(hi, N)]):.6g} s ({str(exc).splitlines()[-1][:200]})",
                    float(t[lo]),
                    name,
                ) from None
            calls += 1
            if not np.abs(z).max() < DIVERGENCE_BOUND:  # NaN fails the test too
                break  # the check of every sample below names the first
        Xs = X[:, 1:b]  # the samples integrated, scaled
        if not (Xs.max() < DIVERGENCE_BOUND and Xs.min() > -DIVERGENCE_BOUND):
            bad = ~(np.abs(Xs) < DIVERGENCE_BOUND)
            col = int(np.flatnonzero(bad.any(axis=0))[0])
            j = int(np.flatnonzero(bad[:, col])[0])
            labels = list(state_labels) if state_labels is not None else None
            raise SimulationError(
                f"state {labels[j] if labels else j!r} diverged (beyond "
                f"{DIVERGENCE_BOUND:g} times its typical size {sig[j]:g}, or not finite)",
                float(t[1 + col]),
                name,
            )
        Xs *= sig[:, None]
        stats = {
            "groups": len(groups),
            "affine_groups": sum(g[2] for g in groups),
            "calls": calls,
            "compiled": self.compiled,
        }
        return Trajectory(X, Y, V, stats)

    def signals(self, X, U, M, p) -> np.ndarray:
        """Every block output and input (``LoopModel.signal_names``) at each sample, from
        states, inputs and sample masks."""
        n = X.shape[1]
        out = np.empty((len(self.model.signal_names), n))
        for a in range(0, n, _EVAL_BATCH):
            b = min(n, a + _EVAL_BATCH)
            pad = _EVAL_BATCH - (b - a)
            args = [np.pad(A[:, a:b], ((0, 0), (0, pad)), mode="edge") for A in (X, U, M)]
            out[:, a:b] = np.asarray(self._signals(*args, p))[:, : b - a]
        return out

    def _controls(self, t, U, Mi, M, starts, shape: BatchCall) -> np.ndarray:
        """Controls (n_ctrl, len(starts)) of the groups of one shape starting at
        ``starts`` (layout in :mod:`.group_function`)."""
        G, nu, nm = shape.G, self.nu, self.nm
        ks = np.asarray(starts)
        C = np.empty((shape.n_ctrl, ks.size))
        C[0] = t[ks]
        C[1] = t[ks + 1] - t[ks]
        idx = ks[:, None] + np.arange(G + 1)[None, :]
        # column-major (sample by sample), as the group function reshapes it
        C[2 : 2 + nu * (G + 1)] = U[:, idx].transpose(1, 2, 0).reshape(ks.size, -1).T
        if nm:
            off = 2 + nu * (G + 1)
            idm = ks[:, None] + np.arange(G)[None, :]
            C[off : off + nm] = Mi[:, ks]
            C[off + nm :] = M[:, idm + 1].transpose(1, 2, 0).reshape(ks.size, -1).T
        return C
