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
- The integration is C compiled once per loop structure (:mod:`.compiler`).  RODAS4
  is one plain C function that integrates a list of groups on the run's own arrays
  (:mod:`.run_call`: no per-group copies).
  CasADi's integrators are batch functions that integrate a chain of groups, each
  with its controls copied out, per call (``mapaccum``, :mod:`.group_function`,
  :mod:`.batch_call`).  The block parameters and the state scaling are run-time
  arguments, so one compiled loop serves every parameter set (Monte Carlo) and
  tolerance scaling.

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
from .batch_call import BatchCall, integrate_batches
from .compiler import compile_functions, compiler
from .group_function import (
    MAX_STEPS,
    batch_function,
    packed_parameters,
    padding_controls,
)
from .memory import keep_heap_pad
from .rodas import rodas_unit
from .run_call import RunCall
from .samples import (
    JUMP_TOL,
    breaks,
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


def _batch_size(key: tuple[int, bool]) -> int:
    """Groups per call of a CasADi batch function of one shape (:data:`_BATCH`)."""
    return _BATCH.get(key, _BATCH_DEFAULT)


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
        ``groups`` integrated (``affine_groups`` of them affine), ``calls`` of the
        compiled functions (RODAS4's run function, or CasADi's batch functions),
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
def _functions(req: _Request) -> tuple[list, bool, object]:
    """The batch functions of a request (none for RODAS4 in C), the output function, whether
    they are compiled, and RODAS4's run function or None (a memo: a study that builds many
    loops of one structure, e.g. a report's 43, generates the C once per process; the disk
    cache already spares the compiler)."""
    model, req.model = req.model, None  # the memo keeps the key, not the first loop
    signals = model.function("signals").map("signals_batch", "serial", _EVAL_BATCH, [3], [])
    solver = req.solver
    if solver == "rodas4":
        if req.compile and compiler() is not None:
            unit = rodas_unit(model, req.rtol, DIVERGENCE_BOUND)
            (signals, run), compiled = compile_functions([signals], "wingctl_loop", [unit])
            return [signals], compiled, run
        solver = "rosenbrock"  # no C compiler: CasADi's, in its virtual machine
    fns = [
        batch_function(model, G, affine, req.rtol, solver, _batch_size((G, affine)))
        for G, affine in req.keys
    ]
    fns.append(signals)
    if req.compile and solver == "rosenbrock":
        return (*compile_functions(fns, "wingctl_loop"), None)
    return fns, False, None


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
        req = _Request(model, self.rtol, solver, keys, compile)
        loaded, self.compiled, run = _functions(req)
        fallback = solver == "rodas4" and not self.compiled
        self.method = "rosenbrock (rodas4 needs a C compiler)" if fallback else solver
        ny = int(model.y.numel())
        self._keys = keys
        self._run = None if run is None else RunCall(run, self.n, max(G for G, _ in keys))
        self._shapes = (
            {
                key: BatchCall(
                    key[0],
                    f,
                    _batch_size(key),
                    padding_controls(model, key[0]),
                    self.n,
                    ny,
                )
                for key, f in zip(keys, loaded[:-1], strict=True)
            }
            if run is None
            else {}
        )
        self._signals = loaded[-1]
        self.group = group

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
            The integrator failed (with the time span of the failed group, or of the
            failed batch of groups for CasADi's integrators), or a state diverged
            (beyond 1e9 times its typical size, or not finite; with the first sample
            time where one did).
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
        pw = tuple(G for G, affine in self._keys if not affine)
        af = tuple(G for G, affine in self._keys if affine)
        jump, kink = breaks(t, U, Mi)
        groups = sample_groups(jump, pw, kink, af)
        z = np.asarray(x0, dtype=float) / sig
        if self._run is not None:
            calls, fail = self._run(t, U, M, Mi, groups, z, pp, X, Y, V)
        else:
            calls, fail = integrate_batches(
                self._shapes, t, U, M, Mi, groups, z, pp, sig, DIVERGENCE_BOUND, X, Y, V
            )
        if fail is not None and fail.kind == "diverged":
            labels = list(state_labels) if state_labels is not None else None
            j = fail.b
            raise SimulationError(
                f"state {labels[j] if labels else j!r} diverged (beyond "
                f"{DIVERGENCE_BOUND:g} times its typical size {sig[j]:g}, or not finite)",
                float(t[fail.a]),
                name,
            )
        if fail is not None:
            raise SimulationError(
                f"the {self.method} integrator failed between t = {t[fail.a]:.6g} and "
                f"{float(t[fail.b]):.6g} s ({fail.text})",
                float(t[fail.a]),
                name,
            )
        stats = {
            "groups": len(groups),
            "affine_groups": int(groups[:, 2].sum()),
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
