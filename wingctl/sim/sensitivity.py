"""Forward sensitivities of any loop by automatic differentiation, on the compiled path.

For a loop ``x' = f(x, u, m, p)``, ``y = g(x, u, m, p)`` and a direction ``v`` in its
parameter vector, the sensitivity ``S = dx/ds`` of the trajectory to ``p + s v``
obeys the variational equation (Hairer, Norsett & Wanner, *Solving Ordinary
Differential Equations I*, 2nd ed., 1993, Sec. I.14)

    S' = (df/dx) S + (df/dp) v,      dy/ds = (dg/dx) S + (dg/dp) v,

with ``S(0) = dx0/ds``.  :func:`sensitivity_model` appends k such equations to a
loop's :class:`~wingctl.system.LoopModel`: the right-hand sides are CasADi
directional derivatives (``jtimes``) of the loop's own expressions, so nothing is
written twice.  The directions are run-time parameters (appended to the
parameter vector), so one compiled model serves every parameter set and every
choice of free parameters with the same count k.  The result is an ordinary
LoopModel: :class:`~wingctl.sim.Simulator` integrates the state and its
sensitivities together (the integrator's error control covers both) on the
same input grid, jumps and groups as the loop alone.

:func:`steady_sensitivity` gives ``S(0)`` when a run starts at rest:
``f(x0(s), u0, p + s v) = 0`` gives ``dx0/ds = -(df/dx)^-1 (df/dp) v``.
"""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np

from ..system.compose import LoopModel

__all__ = ["sensitivity_model", "split_sensitivities", "steady_sensitivity"]


def sensitivity_model(lm: LoopModel, k: int) -> LoopModel:
    """The loop with the variational equations of k parameter directions (module notes).

    Parameters
    ----------
    lm : LoopModel
        The loop's equations (:func:`wingctl.system.loop_model`).
    k : int
        Number of directions (>= 1).

    Returns
    -------
    LoopModel
        States ``[x, S_1, ..., S_k]`` (each S_j of the loop's size), outputs
        ``[y, dy/ds_1, ..., dy/ds_k]``, parameters ``[p, v_1, ..., v_k]``
        (``v_j`` of the loop's parameter size; zero by default).  Its
        ``signals`` are the loop's own.  Its state ``scales`` are the loop's,
        repeated for each S_j (the size of a sensitivity to a direction of unit
        size); a caller that knows its directions' sizes passes better ones to
        the integration, as :class:`wingctl.calibrate.bench.BenchPlant` does.

    Examples
    --------
    >>> from wingctl.system import gust_loop, loop_model
    >>> lm = loop_model(gust_loop(observer=None, controller=None))
    >>> s = sensitivity_model(lm, 2)
    >>> s.nstates == 3 * lm.nstates, s.p.numel() == 3 * lm.p.numel()
    (True, True)
    """
    if isinstance(k, bool) or not isinstance(k, int) or k < 1:
        raise ValueError(f"k = {k!r} directions must be an integer >= 1")
    n, npar = lm.nstates, int(lm.p.numel())
    S = ca.SX.sym("S", n, k)
    V = ca.SX.sym("V", npar, k)
    dS = [ca.jtimes(lm.dx, lm.x, S[:, j]) + ca.jtimes(lm.dx, lm.p, V[:, j]) for j in range(k)]
    dY = [ca.jtimes(lm.y, lm.x, S[:, j]) + ca.jtimes(lm.y, lm.p, V[:, j]) for j in range(k)]
    out = dataclasses.replace(
        lm,
        x=ca.vertcat(lm.x, ca.vec(S)),
        p=ca.vertcat(lm.p, ca.vec(V)),
        dx=ca.vertcat(lm.dx, *dS),
        y=ca.vertcat(lm.y, *dY),
        y_valid=ca.vertcat(lm.y_valid, *([lm.y_valid] * k)),
        p0=np.r_[lm.p0, np.zeros(npar * k)],
        _cache={},
    )
    scales = np.tile(lm.scales, k + 1)
    scales.flags.writeable = False
    out.derived("scales", lambda _: scales)  # the blocks declare the loop's states only
    return out


def steady_sensitivity(
    lm: LoopModel, x0: np.ndarray, u0: np.ndarray, p: np.ndarray, V: np.ndarray
) -> np.ndarray:
    """``dx0/ds`` of a steady state ``x0`` along each column of ``V`` (module notes).

    Parameters
    ----------
    lm : LoopModel
        The loop (not its sensitivity model).
    x0, u0 : ndarray
        The steady state and its constant inputs.
    p : ndarray
        The loop's parameter vector.
    V : ndarray, shape (npar, k)
        The directions.

    Returns
    -------
    ndarray, shape (nstates, k)
    """
    fn = ca.Function("loop_dfdp", [lm.x, lm.u, lm.m, lm.p], [ca.jacobian(lm.dx, lm.p)])
    m = np.ones(lm.m.numel())
    A = lm.numeric("fjac")(x0, u0, m, p)[1]
    Fp = np.array(fn(x0, u0, m, p), dtype=float)
    return -np.linalg.solve(A, Fp @ np.asarray(V, dtype=float))


def split_sensitivities(Y: np.ndarray, ny: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Outputs of a sensitivity model as ``(y, dy)``: shapes (ny, N) and (k, ny, N)."""
    return Y[:ny], Y[ny : ny * (k + 1)].reshape(k, ny, -1)
