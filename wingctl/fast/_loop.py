"""A wingctl loop as one compiled right-hand side (numba).

A loop is described by a small *program* of integer tables (which block, in
which order, reading which signals) and one flat float array of parameters;
:mod:`wingctl.fast.program` builds both from a
:class:`~wingctl.interconnect.FlatInterconnect`.  The functions here
interpret that program: one compiled function serves every loop made of
wingctl's blocks, and it is compiled once and cached on disk
(``cache=True``), so no code is generated per loop.

Each block kind below is the same arithmetic, in the same order, as its
Python kernel in :mod:`wingctl.blocks` (the program builder checks that
they agree before a program is used).

Program layout (``prog``, int64, one row per block, in evaluation order)::

    kind, x offset, nx, y offset, ny, u offset, nu, parameter offset

``feed`` (int64, one row per block input, in block-input order) gives each
input's source: ``(0, 0)`` zero, ``(1, i)`` system input i, ``(2, j)`` block
output j.  ``outs`` (int64) gives each system output: ``(2, j)`` block
output j, ``(3, k)`` block input k.
"""

from __future__ import annotations

import numba as nb
import numpy as np

# block kinds
HOLD, ACTUATOR, WING, ESKIN, EKF, REFERENCE, PI = range(7)

# columns of a program row
KIND, XOFF, NX, YOFF, NY, UOFF, NU, POFF = range(8)

# wing-model parameter block (after the three mass-series coefficient lists)
WM_K, WM_NKA, WM_DNKA, WM_D, WM_THNAT, WM_TTH, WM_TAL, WM_T0, WM_FTH, WM_FAL, WM_F0 = (
    0,
    1,
    5,
    8,
    9,
    10,
    11,
    12,
    13,
    14,
    15,
)
WM_TAIL = 16


@nb.njit(cache=True, inline="always")
def _mass(th, prm, o):
    """(M, M', M'', offset of the wing-model tail) from the series at prm[o:]."""
    n = int(prm[o])
    z = th * th
    M = 0.0
    Mz = 0.0
    Mzz = 0.0
    p = o + 1
    for i in range(n):
        M = M * z + prm[p + i]
    p += n
    for i in range(n - 1):
        Mz = Mz * z + prm[p + i]
    p += n - 1
    for i in range(n - 2):
        Mzz = Mzz * z + prm[p + i]
    p += n - 2
    return M, 2.0 * th * Mz, 2.0 * Mz + 4.0 * z * Mzz, p


@nb.njit(cache=True, inline="always")
def _nka(P, prm, w):
    out = 0.0
    for i in range(4):
        out = out * P + prm[w + WM_NKA + i]
    return out


@nb.njit(cache=True)
def accel(th, thd, P, al, prm, o):
    """theta'' of the wing model stored at prm[o:] (same as WingModel.accel)."""
    M, dM, _d2M, w = _mass(th, prm, o)
    N = (
        0.5 * dM * thd * thd
        + prm[w + WM_K] * th
        + _nka(P, prm, w) * (th - prm[w + WM_THNAT])
        + prm[w + WM_D] * thd
        + (prm[w + WM_TTH] * th + prm[w + WM_TAL] * al + prm[w + WM_T0])
    )
    return -N / M


@nb.njit(cache=True)
def accel_partials(th, thd, P, al, prm, o):
    """(a, da/dtheta, da/dtheta_dot, da/dalpha) (same as WingModel.accel_partials)."""
    M, dM, d2M, w = _mass(th, prm, o)
    nka = _nka(P, prm, w)
    N = (
        0.5 * dM * thd * thd
        + prm[w + WM_K] * th
        + nka * (th - prm[w + WM_THNAT])
        + prm[w + WM_D] * thd
        + (prm[w + WM_TTH] * th + prm[w + WM_TAL] * al + prm[w + WM_T0])
    )
    a = -N / M
    dN_dth = 0.5 * d2M * thd * thd + prm[w + WM_K] + nka + prm[w + WM_TTH]
    dN_dthd = dM * thd + prm[w + WM_D]
    return a, -(dN_dth + a * dM) / M, -dN_dthd / M, -prm[w + WM_TAL] / M


@nb.njit(cache=True)
def _tail(prm, o):
    n = int(prm[o])
    return o + 1 + n + (n - 1) + (n - 2)


@nb.njit(cache=True)
def _block_out(kind, x, xo, u, uo, prm, po, y, yo):
    if kind == HOLD:
        y[yo] = prm[po]
    elif kind == ACTUATOR:
        y[yo] = x[xo]
    elif kind == WING:
        w = _tail(prm, po)
        y[yo] = x[xo]
        y[yo + 1] = prm[w + WM_FTH] * x[xo] + prm[w + WM_FAL] * u[uo + 1] + prm[w + WM_F0]
    elif kind == ESKIN:
        y[yo] = u[uo] + u[uo + 1]
    elif kind == EKF:
        y[yo] = x[xo]
        y[yo + 1] = x[xo + 1]
        y[yo + 2] = x[xo + 2]
    elif kind == REFERENCE:
        y[yo] = (u[uo] - prm[po + 1] * u[uo + 1] - prm[po + 2]) / prm[po]
    elif kind == PI:
        v = prm[po] * (u[uo] - _pi_feedback(u, uo, prm, po)) + x[xo]
        y[yo] = _clip(v, prm[po + 3], prm[po + 4])


@nb.njit(cache=True, inline="always")
def _pi_feedback(u, uo, prm, po):
    # PIKernel.feedback: theta_meas, or theta_hat (third input) while it is NaN
    y = u[uo + 1]
    if y != y and prm[po + 5] != 0.0:
        return u[uo + 2]
    return y


@nb.njit(cache=True, inline="always")
def _clip(v, lo, hi):
    # Python's min(max(v, lo), hi), NaN passing through
    if v != v:
        return v
    m = lo if lo > v else v
    return hi if hi < m else m


@nb.njit(cache=True)
def _block_deriv(kind, x, xo, u, uo, prm, po, dx):
    if kind == ACTUATOR:
        dx[xo] = (u[uo] - x[xo]) / prm[po]
    elif kind == WING:
        dx[xo] = x[xo + 1]
        dx[xo + 1] = accel(x[xo], x[xo + 1], u[uo], u[uo + 1], prm, po)
    elif kind == EKF:
        th = x[xo]
        thd = x[xo + 1]
        al = x[xo + 2]
        s00 = x[xo + 3]
        s01 = x[xo + 4]
        s02 = x[xo + 5]
        s11 = x[xo + 6]
        s12 = x[xo + 7]
        s22 = x[xo + 8]
        ymeas = u[uo]
        P = u[uo + 1]
        a, a_th, a_thd, a_al = accel_partials(th, thd, P, al, prm, po)
        q = _tail(prm, po) + WM_TAIL
        ir = prm[q + 6]
        r0 = a_th * s00 + a_thd * s01 + a_al * s02
        r1 = a_th * s01 + a_thd * s11 + a_al * s12
        r2 = a_th * s02 + a_thd * s12 + a_al * s22
        d0 = thd
        d1 = a
        d2 = 0.0
        d3 = 2.0 * s01 + prm[q]
        d4 = s11 + r0 + prm[q + 1]
        d5 = s12 + prm[q + 2]
        d6 = 2.0 * r1 + prm[q + 3]
        d7 = r2 + prm[q + 4]
        d8 = prm[q + 5]
        if ymeas == ymeas:  # NaN: a dropped sample, predict only
            e = ymeas - th
            d0 += s00 * ir * e
            d1 += s01 * ir * e
            d2 += s02 * ir * e
            d3 -= s00 * s00 * ir
            d4 -= s00 * s01 * ir
            d5 -= s00 * s02 * ir
            d6 -= s01 * s01 * ir
            d7 -= s01 * s02 * ir
            d8 -= s02 * s02 * ir
        dx[xo] = d0
        dx[xo + 1] = d1
        dx[xo + 2] = d2
        dx[xo + 3] = d3
        dx[xo + 4] = d4
        dx[xo + 5] = d5
        dx[xo + 6] = d6
        dx[xo + 7] = d7
        dx[xo + 8] = d8
    elif kind == PI:
        e = u[uo] - _pi_feedback(u, uo, prm, po)
        v = prm[po] * e + x[xo]
        P_cmd = _clip(v, prm[po + 3], prm[po + 4])
        dx[xo] = prm[po + 1] * e + prm[po + 2] * (P_cmd - v)


@nb.njit(cache=True)
def _signals(x, usys, prog, feed, prm, y, ub):
    """Every block output (y) and every block input (ub), blocks in program order."""
    for r in range(prog.shape[0]):
        uo = prog[r, UOFF]
        for k in range(prog[r, NU]):
            src = feed[uo + k, 0]
            if src == 1:
                ub[uo + k] = usys[feed[uo + k, 1]]
            elif src == 2:
                ub[uo + k] = y[feed[uo + k, 1]]
            else:
                ub[uo + k] = 0.0
        _block_out(prog[r, KIND], x, prog[r, XOFF], ub, uo, prm, prog[r, POFF], y, prog[r, YOFF])
    # blocks without feedthrough ran before their sources: fill their inputs now
    for r in range(prog.shape[0]):
        uo = prog[r, UOFF]
        for k in range(prog[r, NU]):
            if feed[uo + k, 0] == 2:
                ub[uo + k] = y[feed[uo + k, 1]]


@nb.njit(cache=True)
def rhs(x, usys, prog, feed, prm, y, ub, dx):
    """dx = f(x, usys) of the whole loop (y, ub: work arrays)."""
    _signals(x, usys, prog, feed, prm, y, ub)
    for r in range(prog.shape[0]):
        if prog[r, NX]:
            _block_deriv(
                prog[r, KIND], x, prog[r, XOFF], ub, prog[r, UOFF], prm, prog[r, POFF], dx
            )


@nb.njit(cache=True)
def fd_jacobian(x, usys, prog, feed, prm, yw, uw, f0, rel, scales, xt, ft, J):
    """Forward-difference Jacobian J = df/dx at x, given f0 = f(x).

    Column j uses the step ``rel * max(|x_j|, scales_j)``; xt, ft are work arrays.
    """
    n = x.shape[0]
    for j in range(n):
        d = rel * max(abs(x[j]), scales[j])
        for i in range(n):
            xt[i] = x[i]
        xt[j] += d
        rhs(xt, usys, prog, feed, prm, yw, uw, ft)
        for i in range(n):
            J[i, j] = (ft[i] - f0[i]) / d


@nb.njit(cache=True)
def outputs(x, usys, prog, feed, outs, prm, y, ub, out):
    """System outputs at (x, usys)."""
    _signals(x, usys, prog, feed, prm, y, ub)
    for i in range(outs.shape[0]):
        out[i] = y[outs[i, 1]] if outs[i, 0] == 2 else ub[outs[i, 1]]


def rhs_py(x, usys, prog, feed, prm, sizes) -> np.ndarray:
    """Convenience wrapper: allocate the work arrays and return f(x, usys)."""
    n_y, n_u = sizes
    dx = np.zeros(len(x))
    rhs(
        np.ascontiguousarray(x, float),
        np.ascontiguousarray(usys, float),
        prog,
        feed,
        prm,
        np.zeros(n_y),
        np.zeros(n_u),
        dx,
    )
    return dx
