"""The symbolic sampled step: the process model's equations, RK4, the update and the PI.

See :mod:`wingctl.sampled.controller` for what one step does and why.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from ..blocks.base import BlockModel
from ..observers.process import ProcessModel

__all__ = ["RK4_LAMBDA_H", "build_step", "process_equations", "rk4_substeps"]

#: |lambda h| of the fastest mode in an RK4 substep (module notes).
RK4_LAMBDA_H = 0.5


def rk4_substeps(rho: float, duration: float) -> int:
    """RK4 substeps over ``duration`` (s) for a fastest mode of ``rho`` (1/s): ``|lambda h|
    <= RK4_LAMBDA_H`` (at least 1)."""
    return max(1, math.ceil(rho * duration / RK4_LAMBDA_H - 1e-9))


def process_equations(model: ProcessModel, z, u_known, p_plant, rates):
    """(f, h) of the extended model of a process model: the plant block's expressions with
    the disturbances as states, ``d' = -rate d`` (``rates``: symbols or numbers, 1/s)."""
    pl = model.plant
    n_p = len(pl.states)
    u = [
        u_known[model.known.index(n)] if n in model.known else z[n_p + model.disturbances.index(n)]
        for n in pl.input_names
    ]
    dx, y = pl.functions()(z[:n_p], ca.vertcat(*u), ca.DM.ones(pl.m.numel()), p_plant)
    f = ca.vertcat(dx, *[-rates[i] * z[n_p + i] for i in range(len(model.disturbances))])
    return f, y[pl.output_names.index(model.measured)]


def build_step(
    model: ProcessModel,
    T: float,
    n_sub: int,
    pi: BlockModel,
    ref: BlockModel,
    slices: dict,
    n_p: int,
) -> ca.Function:
    n = model.size
    iu = np.triu_indices(n)
    nc = len(iu[0])
    x = ca.SX.sym("x", n + nc + 1)
    th, Pm, Fr = ca.SX.sym("theta_meas"), ca.SX.sym("P_meas"), ca.SX.sym("F_ref")
    p = ca.SX.sym("p", n_p)

    def sl(name):
        a, b = slices[name]
        return p[a:b]

    pp, rates, Rc = sl("plant"), sl("leak_rate"), sl("R")[0]
    Qm = ca.SX(n, n)
    for k, (i, j) in enumerate(zip(*iu, strict=True)):
        Qm[i, j] = Qm[j, i] = sl("Q")[k]

    def sym(v):
        S = ca.SX(n, n)
        for k, (i, j) in enumerate(zip(*iu, strict=True)):
            S[i, j] = S[j, i] = v[k]
        return S

    def tri(S):
        return ca.vertcat(*[S[i, j] for i, j in zip(*iu, strict=True)])

    # the process model's f, h and their Jacobians, once, as functions of (z, P)
    zs, Ps = ca.SX.sym("z", n), ca.SX.sym("P")
    f, h = process_equations(model, zs, [Ps], pp, rates)
    fh = ca.Function("fh", [zs, Ps, p], [f, h, ca.jacobian(f, zs), ca.jacobian(h, zs)])
    # -- update (Joseph form), masked for a dropped sample
    valid = ca.fabs(th) < math.inf
    y = ca.if_else(valid, th, 0.0)
    z, S = x[:n], sym(x[n : n + nc])
    _, hz, _, C = fh(z, Pm, p)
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
    # -- predict over one period, P held at its sample (RK4, fixed substeps)
    h_s = T / n_sub

    def rhs(zv, Sv):
        fz, _, A, _ = fh(zv, Pm, p)
        return fz, A @ Sv + Sv @ A.T + Qm

    zk, Sk = z_post, S_post
    for _ in range(n_sub):
        k1 = rhs(zk, Sk)
        k2 = rhs(zk + 0.5 * h_s * k1[0], Sk + 0.5 * h_s * k1[1])
        k3 = rhs(zk + 0.5 * h_s * k2[0], Sk + 0.5 * h_s * k2[1])
        k4 = rhs(zk + h_s * k3[0], Sk + h_s * k3[1])
        zk = zk + h_s / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        Sk = Sk + h_s / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    x_next = ca.vertcat(zk, tri(0.5 * (Sk + Sk.T)), I_next)
    return ca.Function(
        "wingctl_step_p",
        [x, th, Pm, Fr, p],
        [x_next, P_cmd, alpha_hat, theta_ref, z_post],
        ["x", "theta_meas", "P_meas", "F_ref", "p"],
        ["x_next", "P_cmd", "alpha_hat", "theta_ref", "z_post"],
    )
