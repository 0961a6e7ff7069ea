"""The symbolic sampled step: the process model's equations, RK4, the update and the PI.

See :mod:`wingctl.sampled.controller` for what one step does and why.  The
prediction's RK4 substep is written once (:func:`rk4_substep`) and repeated by
``Function.fold``; :func:`build_step` returns that MX Function, whose
``expand()`` is the unrolled SX step Python evaluates and differentiates, and
:func:`folded_step` the same with the parameters baked in, which the C export
generates (the substep once, called n times: docs/export.md).
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from ..blocks.base import BlockModel
from ..observers.process import ProcessModel, extended_equations

__all__ = [
    "RK4_LAMBDA_H",
    "build_step",
    "folded_step",
    "rk4_substep",
    "rk4_substeps",
]

#: |lambda h| of the fastest mode in an RK4 substep (module notes).
RK4_LAMBDA_H = 0.5


def rk4_substeps(rho: float, duration: float) -> int:
    """RK4 substeps over ``duration`` (s) for a fastest mode of ``rho`` (1/s): ``|lambda h|
    <= RK4_LAMBDA_H`` (at least 1)."""
    return max(1, math.ceil(rho * duration / RK4_LAMBDA_H - 1e-9))


def build_step(
    model: ProcessModel,
    T: float,
    n_sub: int,
    pi: BlockModel,
    ref: BlockModel,
    slices: dict,
    n_p: int,
    values=None,
) -> ca.Function:
    """The sampled step as an MX Function whose prediction is one RK4 substep folded.

    The update, lift inversion and PI are one SX Function; the prediction is one RK4
    substep (an SX Function of its carry ``[z; vec Sigma; P; p]``) repeated ``n_sub``
    times by ``Function.fold``, so the generated C holds the substep once and calls it
    ``n_sub`` times.  ``expand()`` of the result is the unrolled SX graph, operation for
    operation (what Python evaluates and differentiates).

    Parameters
    ----------
    model : ProcessModel
        What the observer believes.
    T : float
        Sample period, s.
    n_sub : int
        RK4 substeps per period.
    pi, ref : BlockModel
        The PI and lift-inversion blocks.
    slices : dict of str to (int, int)
        Named slices of the parameter vector.
    n_p : int
        Its size.
    values : array_like, optional
        The parameter vector's values: baked in (constants folded inside the substep)
        and the input ``p`` dropped.

    Returns
    -------
    casadi.Function
        ``(x, theta_meas, P_meas, F_ref[, p]) -> (x_next, P_cmd, alpha_hat, theta_ref,
        z_post)``.
    """
    n = model.size
    iu = np.triu_indices(n)
    nc = len(iu[0])
    x = ca.SX.sym("x", n + nc + 1)
    th, Pm, Fr = ca.SX.sym("theta_meas"), ca.SX.sym("P_meas"), ca.SX.sym("F_ref")
    p = ca.SX.sym("p", n_p)
    # p itself, or its values (SX folds the constants into every expression below)
    pv = p if values is None else ca.SX(ca.DM(np.asarray(values, float)))

    def sl(name):
        a, b = slices[name]
        return pv[a:b]

    pp, rates, Rc = sl("plant"), sl("leak_rate"), sl("R")[0]

    # the process model's f, h and their Jacobians, once, as functions of (z, P)
    zs, Ps = ca.SX.sym("z", n), ca.SX.sym("P")
    f, h = extended_equations(model, zs, [Ps], pp, rates)
    fh = ca.Function("fh", [zs, Ps, p], [f, h, ca.jacobian(f, zs), ca.jacobian(h, zs)])
    # -- update (Joseph form), masked for a dropped sample
    valid = ca.fabs(th) < math.inf
    y = ca.if_else(valid, th, 0.0)
    z, S = x[:n], _sym(x[n : n + nc], n)
    _, hz, _, C = fh(z, Pm, pv)
    Rd = Rc / T
    K = valid * (S @ C.T) / (C @ S @ C.T + Rd)
    z_post = z + K * (y - hz)
    IKC = ca.SX.eye(n) - K @ C
    S_post = IKC @ S @ IKC.T + Rd * (K @ K.T)
    # -- lift inversion and PI: the blocks' own expressions
    alpha_hat = z_post[n - len(model.disturbances)]
    theta_hat = z_post[[s.name for s in model.plant.states].index(model.measured)]
    _, theta_ref = ref.functions()([], ca.vertcat(Fr, alpha_hat), [], sl("lift"))
    kp_ki = sl("pi")
    e = theta_ref - ca.if_else(valid, y, theta_hat)
    I_pre = x[-1] + T * kp_ki[1] * e
    dI, P_cmd = pi.functions()(I_pre, ca.vertcat(theta_ref, y, theta_hat), valid, kp_ki)
    I_next = x[-1] + T * dI
    ins = [x, th, Pm, Fr] + ([p] if values is None else [])
    update = ca.Function(
        "wingctl_update",
        ins,
        [ca.vertcat(z_post, ca.vec(S_post)), I_next, P_cmd, alpha_hat, theta_ref, z_post],
    )
    # -- predict over one period, P held at its sample: one RK4 substep, folded
    predict = rk4_substep(fh, n, T / n_sub, slices, n_p, values).fold(n_sub)
    xm = update.mx_in()
    zS, I_next, P_cmd, alpha_hat, theta_ref, z_post = update(*xm)
    carry = ca.vertcat(zS, xm[2], *([xm[4]] if values is None else []))
    zk_Sk = predict(carry)
    zk, Sk = zk_Sk[:n], ca.reshape(zk_Sk[n : n + n * n], n, n)
    sym_upper = ca.vertcat(*[0.5 * (Sk[i, j] + Sk[j, i]) for i, j in zip(*iu, strict=True)])
    return ca.Function(
        "wingctl_step_p",
        xm,
        [ca.vertcat(zk, sym_upper, I_next), P_cmd, alpha_hat, theta_ref, z_post],
        ["x", "theta_meas", "P_meas", "F_ref", "p"][: len(xm)],
        ["x_next", "P_cmd", "alpha_hat", "theta_ref", "z_post"],
    )


def folded_step(*args, values) -> ca.Function:
    """``(x, theta_meas, P_meas, F_ref) -> (x_next, P_cmd, alpha_hat)``: :func:`build_step`
    of ``args`` with the parameter ``values`` baked in and the fold kept (MX), the form
    the C export generates: the RK4 substep once, called ``n_sub`` times."""
    fn = build_step(*args, values=values)
    ins = fn.mx_in()
    return ca.Function(
        "wingctl_step_fold",
        ins,
        fn.call(ins)[:3],
        ["x", "theta_meas", "P_meas", "F_ref"],
        ["x_next", "P_cmd", "alpha_hat"],
    )


def _sym(v, n: int) -> ca.SX:
    """The symmetric n x n matrix of its upper triangle ``v`` (row by row)."""
    S = ca.SX(n, n)
    for k, (i, j) in enumerate(zip(*np.triu_indices(n), strict=True)):
        S[i, j] = S[j, i] = v[k]
    return S


def rk4_substep(
    fh: ca.Function, n: int, h_s: float, slices: dict, n_p: int, values=None
) -> ca.Function:
    """One RK4 substep of the prediction, as an SX Function of its carry.

    ``z' = f(z, P)``, ``Sigma' = A Sigma + Sigma A^T + Q`` (A = df/dz), P held.  The carry
    is ``[z; vec Sigma; P; p]`` (without ``p`` if ``values`` bakes it in); the substep
    returns it with z and Sigma advanced by ``h_s`` (s), so ``fold`` repeats it.  Sigma is
    kept whole (not its triangle) so that the operations are those of the unrolled step.
    ``fh``: ``(z, P, p) -> (f, h, df/dz, dh/dz)``.
    """
    nz = n + n * n
    c = ca.SX.sym("c", nz + 1 + (n_p if values is None else 0))
    zk, Sk, Pm = c[:n], ca.reshape(c[n:nz], n, n), c[nz]
    pv = c[nz + 1 :] if values is None else ca.SX(ca.DM(np.asarray(values, float)))
    a, b = slices["Q"]
    Qm = _sym(pv[a:b], n)

    def rhs(zv, Sv):
        fz, _, A, _ = fh(zv, Pm, pv)
        return fz, A @ Sv + Sv @ A.T + Qm

    k1 = rhs(zk, Sk)
    k2 = rhs(zk + 0.5 * h_s * k1[0], Sk + 0.5 * h_s * k1[1])
    k3 = rhs(zk + 0.5 * h_s * k2[0], Sk + 0.5 * h_s * k2[1])
    k4 = rhs(zk + h_s * k3[0], Sk + h_s * k3[1])
    zk = zk + h_s / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
    Sk = Sk + h_s / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return ca.Function("wingctl_rk4_substep", [c], [ca.vertcat(zk, ca.vec(Sk), c[nz:])])
