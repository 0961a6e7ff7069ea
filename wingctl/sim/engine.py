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
- The integrator is CasADi's ``rosenbrock`` (an 8-stage, stiffly accurate,
  L-stable Rosenbrock-Wanner method of order 5 with an embedded order-4 error
  estimate; a one-step method restarts at a jump for free).  Chosen by
  measurement over SUNDIALS CVODES through CasADi, which ``solver="cvodes"``
  still offers: on the paper's scenarios CVODES needed 2.6x the steps at 5x the
  error with restarts at the group boundaries, and its per-sample restarts on
  e-skin noise cost 5x the time (benchmarks/run.py, docs/architecture.md).
- The group function and a chained batch of them (``mapaccum``) are generated
  as C and compiled once per loop structure (:mod:`.compiler`); the block
  parameters and the state scaling are run-time arguments, so one compiled
  loop serves every parameter set (Monte Carlo) and tolerance scaling.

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

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import SimulationError
from ..system.compose import LoopModel
from .batch_call import BatchCall
from .compiler import compile_functions
from .samples import (
    JUMP_TOL,
    affine_kinks,
    interval_masks,
    jump_samples,
    masks_of,
    sample_groups,
)

__all__ = ["JUMP_TOL", "Simulator", "Trajectory", "jump_samples", "masks_of"]

#: Groups integrated by one call of a compiled batch function (per shape: size, affine).
_BATCH = {(1, False): 64, (256, True): 2}
_BATCH_DEFAULT = 16

#: Sizes of the affine groups (module notes), in intervals.
_AFFINE = (256,)

#: Samples per call of the compiled output and signal functions.
_EVAL_BATCH = 256

#: Steps allowed within one sample interval before the integration counts as failed: a
#: healthy run takes a few (the solver steps over many samples at once), a run stuck at
#: a discontinuity or a blow-up would take the solver's default 10,000, about 0.1 s each.
MAX_STEPS = 1000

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


def _head(v, k: int):
    """The first k entries of a column (CasADi slices a 1 x 1 column to 1 x 0 for k = 0)."""
    return v[:k] if k else type(v)(0, 1)


class Simulator:
    """A loop compiled for simulation (see the module notes).

    Parameters
    ----------
    model : LoopModel
        The loop's composed equations.
    rtol : float
        Relative tolerance (and absolute tolerance on the scaled states).
    solver : {"rosenbrock", "cvodes"}
        The CasADi integrator (module notes); ``cvodes`` runs in CasADi's virtual
        machine (SUNDIALS cannot be generated as C).
    group : int
        Intervals per group where the inputs are smooth.
    compile : bool
        Generate and compile C (default; falls back to CasADi's virtual machine when
        there is no C compiler).

    Attributes
    ----------
    compiled : bool
        Whether the integration runs as compiled C.
    """

    def __init__(
        self,
        model: LoopModel,
        *,
        rtol: float = 1e-6,
        solver: str = "rosenbrock",
        group: int = 16,
        compile: bool = True,
    ) -> None:
        if solver not in ("rosenbrock", "cvodes"):
            raise ValueError(f"solver must be 'rosenbrock' or 'cvodes', got {solver!r}")
        if not (math.isfinite(rtol) and 1e-14 <= rtol <= 1e-2):
            raise ValueError(f"rtol = {rtol!r} is outside its valid range [1e-14, 1e-2]")
        if isinstance(group, bool) or not isinstance(group, int) or not 1 <= group <= 256:
            raise ValueError(f"group = {group!r} must be an integer in [1, 256]")
        self.model = model
        self.rtol = float(rtol)
        self.solver = solver
        self.n = model.nstates
        self.nu = int(model.u.numel())
        self.nm = int(model.m.numel())
        shapes = sorted({1, max(1, group // 4), group})
        keys = [(G, False) for G in shapes] + [(G, True) for G in _AFFINE if G > group]
        fns = [self._batch_function(G, affine) for G, affine in keys]
        fns.append(model.function("signals").map("signals_batch", "serial", _EVAL_BATCH, [3], []))
        if compile and solver == "rosenbrock":
            loaded, self.compiled = compile_functions(fns, "wingctl_loop")
        else:
            loaded, self.compiled = fns, False
        ny = int(model.y.numel())
        self._shapes = {
            key: BatchCall(
                key[0], f, _BATCH.get(key, _BATCH_DEFAULT), self._n_ctrl(key[0]), self.n, ny
            )
            for key, f in zip(keys, loaded[: len(keys)], strict=True)
        }
        self._signals = loaded[len(keys)]
        self.group = group

    # -- construction ----------------------------------------------------------------
    def _n_ctrl(self, G: int) -> int:
        # t_group, h, the G + 1 input samples, the group's interval mask, G sample masks
        return 2 + self.nu * (G + 1) + self.nm * (G + 1)

    def _batch_function(self, G: int, affine: bool = False) -> ca.Function:
        lm = self.model
        n, nu, nm = self.n, self.nu, self.nm
        npar = int(lm.p.numel())
        tau = ca.SX.sym("tau")
        z = ca.SX.sym("z", n)
        c = ca.SX.sym("c", self._n_ctrl(G))
        pp = ca.SX.sym("pp", npar + n)
        h = c[1]
        U = ca.reshape(c[2 : 2 + nu * (G + 1)], nu, G + 1)
        # the masks are constant within a group (a change of mask ends a group)
        m = c[2 + nu * (G + 1) : 2 + nu * (G + 1) + nm]
        if G == 1 or affine:
            u = U[:, 0] + (tau / G) * (U[:, G] - U[:, 0])
        else:
            j = ca.fmin(ca.fmax(ca.floor(tau), 0), G - 1)
            fr = tau - j
            u = ca.SX.zeros(nu)
            for k in range(G):
                u = u + (j == k) * (U[:, k] + fr * (U[:, k + 1] - U[:, k]))
        sig, p = pp[npar:], _head(pp, npar)
        f = ca.substitute(lm.dx, ca.vertcat(lm.x, lm.u, lm.m, lm.p), ca.vertcat(sig * z, u, m, p))
        dae = {"x": z, "t": tau, "p": ca.vertcat(c, pp), "ode": h * f / sig}
        opts = {"reltol": self.rtol, "abstol": self.rtol}
        if self.solver == "rosenbrock":
            # the first step of a group spans four samples: CasADi's default guess starts at
            # 1e-6 samples when the state is at rest and needs about ten steps per group to
            # grow back (3x slower); the whole group as a first step passes the error test
            # with a larger real error (measured on the paper's gusts, benchmarks/run.py)
            opts["step0"] = min(float(G), 4.0)
            opts["max_num_steps"] = MAX_STEPS
        if self.solver == "cvodes":
            opts["max_num_steps"] = 100000
        kind = "a" if affine else ""
        integ = ca.integrator(
            f"integ{kind}{G}", self.solver, dae, 0.0, list(range(1, G + 1)), opts
        )
        x0 = ca.MX.sym("x0", n)
        cm = ca.MX.sym("c", self._n_ctrl(G))
        pm = ca.MX.sym("pp", npar + n)
        X = integ(x0=x0, p=ca.vertcat(cm, pm))["xf"]
        # the loop's outputs at the group's G sample times, from the physical states, the
        # input samples and the sample masks
        ny = int(lm.y.numel())
        off = 2 + nu * (G + 1) + nm
        Us = ca.reshape(cm[2 + nu : 2 + nu * (G + 1)], nu, G)
        Ms = ca.reshape(cm[off:], nm, G)
        g = lm.function("g").map(G)
        Y, V = g(X * ca.repmat(pm[npar:], 1, G), Us, Ms, _head(pm, npar))
        args = [x0, cm, pm]
        run = ca.Function("run", args, [X[:, -1], X, ca.reshape(Y, ny, G), V])
        # a padding group (h = 0) is skipped: the state stays, at no integration cost
        zero = ca.MX.zeros(ny, G)
        stay = ca.Function("stay", args, [x0, ca.repmat(x0, 1, G), zero, zero])
        step = ca.Function(
            f"group{kind}{G}", args, ca.Function.if_else("pad", run, stay)(cm[1] > 0, *args)
        )
        return step.mapaccum(f"batch{kind}{G}", _BATCH.get((G, affine), _BATCH_DEFAULT))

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
            The integrator failed, or a state diverged (beyond 1e9 times its typical
            size, or not finite), with the time reached.
        """
        lm = self.model
        p = lm.p0 if params is None else np.asarray(params, dtype=float)
        sig = lm.scales if scales is None else np.asarray(scales, dtype=float)
        pp = np.r_[p, sig]
        N = t.size - 1
        M = np.asarray(M, dtype=float).reshape(self.nm, N + 1)
        Mi = interval_masks(M)
        ny = int(lm.y.numel())
        X = np.empty((self.n, N + 1))
        Y = np.empty((ny, N + 1))
        V = np.empty((ny, N + 1))
        X[:, 0] = x0
        y0, v0 = lm.function("g")(x0, U[:, 0], M[:, 0], p)
        Y[:, 0], V[:, 0] = np.asarray(y0).ravel(), np.asarray(v0).ravel()
        pw = tuple(G for G, affine in self._shapes if not affine)
        af = tuple(G for G, affine in self._shapes if affine)
        groups = sample_groups(jump_samples(t, U, Mi), pw, affine_kinks(U), af)
        z = np.asarray(x0, dtype=float) / sig
        calls = 0
        i = 0
        while i < len(groups):
            key = groups[i][1:]
            G = key[0]
            shape = self._shapes[key]
            batch = []
            while i < len(groups) and groups[i][1:] == key and len(batch) < shape.size:
                batch.append(groups[i][0])
                i += 1
            C = self._controls(t, U, Mi, M, batch, shape)
            try:
                zend, Xs, Ys, Vs = shape(z, C, pp)
            except RuntimeError as exc:
                end = float(t[min(batch[-1] + G, N)])
                raise SimulationError(
                    f"the {self.solver} integrator failed between t = {t[batch[0]]:.6g} and "
                    f"{end:.6g} s ({str(exc).splitlines()[-1][:200]})",
                    float(t[batch[0]]),
                    name,
                ) from None
            calls += 1
            a, b = batch[0] + 1, batch[-1] + G + 1  # the batch's samples, contiguous
            n = b - a
            Xs = Xs[:, :n]
            r = np.abs(Xs)
            if not np.all(r < DIVERGENCE_BOUND):
                bad = np.argwhere(~(r < DIVERGENCE_BOUND))
                j, col = int(bad[0][0]), int(bad[0][1])
                labels = list(state_labels) if state_labels is not None else None
                raise SimulationError(
                    f"state {labels[j] if labels else j!r} diverged (beyond "
                    f"{DIVERGENCE_BOUND:g} times its typical size {sig[j]:g}, or not finite)",
                    float(t[a + col]),
                    name,
                )
            X[:, a:b] = Xs * sig[:, None]
            Y[:, a:b] = Ys[:, :n]
            V[:, a:b] = Vs[:, :n]
            z = zend[:, len(batch) - 1].copy()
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

    def _controls(self, t, U, Mi, M, batch, shape: BatchCall) -> np.ndarray:
        G, nu, nm = shape.G, self.nu, self.nm
        C = np.zeros((shape.n_ctrl, shape.size))
        ks = np.asarray(batch)
        C[0, : ks.size] = t[ks]
        C[1, : ks.size] = t[ks + 1] - t[ks]
        idx = ks[:, None] + np.arange(G + 1)[None, :]
        # column-major (sample by sample), as the group function reshapes it
        C[2 : 2 + nu * (G + 1), : ks.size] = U[:, idx].transpose(1, 2, 0).reshape(ks.size, -1).T
        if nm:
            off = 2 + nu * (G + 1)
            idm = ks[:, None] + np.arange(G)[None, :]
            C[off : off + nm, : ks.size] = Mi[:, ks]
            C[off + nm :, : ks.size] = M[:, idm + 1].transpose(1, 2, 0).reshape(ks.size, -1).T
        if ks.size < shape.size:  # padding: zero-length groups, skipped by the batch
            C[2 + nu * (G + 1) :, ks.size :] = 1.0
        return C
