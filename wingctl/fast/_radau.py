"""Radau IIA (order 5) on a piecewise-linear input grid, compiled with numba.

Why this method: the closed loop is stiff (poles near -610 and -100 rad/s),
so the method must be L-stable; the inputs are linear between samples, so a
one-step method that never steps across a sample keeps its full order
however rough the input is (e-skin noise puts a slope change at every
sample, which costs a multistep method like LSODA a restart-like cut of
order and step at every sample).  Radau IIA is L-stable, stiffly accurate
and of order 5; its three stages are solved by simplified Newton with the
classical split into one real and one complex n x n system.

Steps end on every grid point (where outputs are wanted and the input's
slope may change) and are subdivided adaptively inside an interval when the
embedded error estimate asks for it.  The error estimate is Hairer and
Wanner's (Solving ODEs II, IV.8): an order-3 embedded solution with an
extra weight on f(t0, y0), filtered through (I - h gamma0 J)^-1.  Its
coefficients are derived in :func:`_tableau` from the collocation nodes.

The Jacobian for Newton is a forward difference of the compiled right-hand
side (13 extra evaluations, well under a microsecond each); it only steers
Newton, the converged stages do not depend on it.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ._loop import fd_jacobian, outputs, rhs


def _tableau():
    """Radau IIA nodes, A, the eigen-split of A^-1 and the error weights E."""
    s6 = math.sqrt(6.0)
    c = np.array([(4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0])
    A = np.zeros((3, 3))
    for j in range(3):
        others = [c[m] for m in range(3) if m != j]
        lj = np.poly1d(np.poly(others)) / np.prod([c[j] - o for o in others])
        P = lj.integ()
        A[:, j] = [P(ci) - P(0.0) for ci in c]
    Ainv = np.linalg.inv(A)
    lam, vec = np.linalg.eig(Ainv)
    ir = int(np.argmin(np.abs(lam.imag)))
    ic = next(i for i in range(3) if i != ir and lam[i].imag > 0)
    V = np.empty((3, 3), complex)
    V[:, 0] = vec[:, ir].real / np.abs(vec[:, ir]).max()
    V[:, 1] = vec[:, ic]
    V[:, 2] = np.conj(vec[:, ic])
    Vinv = np.linalg.inv(V)
    mu_r = float(lam[ir].real)
    mu_c = complex(lam[ic])
    # embedded order-3 solution y0 + h (g0 f(y0) + sum bh_i f(Y_i)), g0 = 1/mu_r
    g0 = 1.0 / mu_r
    M = np.vstack([np.ones(3), c, c * c])
    bh = np.linalg.solve(M, np.array([1.0 - g0, 0.5, 1.0 / 3.0]))
    E = mu_r * np.linalg.solve(A.T, bh - A[2])
    return c, Ainv, V, Vinv, mu_r, mu_c, E


C, AINV, V, VINV, MU_R, MU_C, E = _tableau()
V0R = np.ascontiguousarray(V[:, 0].real)
V1 = np.ascontiguousarray(V[:, 1])
VI0R = np.ascontiguousarray(VINV[0].real)
VI1 = np.ascontiguousarray(VINV[1])

#: A fresh Jacobian is taken after a step whose Newton iteration contracted more
#: slowly than this (Hairer's Radau5 uses 1e-3; a Jacobian costs 13 right-hand
#: sides here, a Newton iteration 3, so a lazier update pays: measured 2x faster
#: on the gust study with the same errors).
JAC_THETA = 0.1

#: Status codes of :func:`integrate`.
OK, STEP_TOO_SMALL, DIVERGED = 0, 1, 2


@nb.njit(cache=True)
def _lu(a, piv):
    n = a.shape[0]
    for k in range(n):
        p = k
        m = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > m:
                m = abs(a[i, k])
                p = i
        piv[k] = p
        if m == 0.0:
            return False
        if p != k:
            for j in range(n):
                tmp = a[k, j]
                a[k, j] = a[p, j]
                a[p, j] = tmp
        for i in range(k + 1, n):
            a[i, k] /= a[k, k]
            f = a[i, k]
            if f != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= f * a[k, j]
    return True


@nb.njit(cache=True)
def _lu_solve(a, piv, b):
    n = a.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= a[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= a[i, j] * b[j]
        b[i] = s / a[i, i]


@nb.njit(cache=True)
def _rms(v, sc):
    s = 0.0
    for i in range(v.shape[0]):
        r = v[i] / sc[i]
        s += r * r
    return math.sqrt(s / v.shape[0])


@nb.njit(cache=True)
def _u_at(ua, du, tau, u):
    for i in range(ua.shape[0]):
        u[i] = ua[i] + tau * du[i]


@nb.njit(cache=True)
def integrate(tg, U, x0, rtol, atol, prog, feed, prm, ny, nu, X, max_steps, newton_tol):
    """Integrate the loop program over the grid ``tg``; states at each grid point into X.

    Returns (status, index of the last grid point reached, accepted steps,
    rejected steps, rhs evaluations, jacobians, LU factorisations).
    """
    n = x0.shape[0]
    ni = U.shape[0]
    y = x0.copy()
    X[:, 0] = y
    scale_typ = atol / rtol
    # work arrays
    yw = np.empty(ny)
    uw = np.empty(nu)
    ua = np.empty(ni)
    du = np.empty(ni)
    uu = np.empty(ni)
    f0 = np.empty(n)
    ft = np.empty(n)
    xt = np.empty(n)
    J = np.empty((n, n))
    LR = np.empty((n, n))
    LC = np.empty((n, n), np.complex128)
    pr = np.empty(n, np.int64)
    pc = np.empty(n, np.int64)
    Z = np.zeros((3, n))
    Zp = np.zeros((3, n))
    F = np.empty((3, n))
    R = np.empty((3, n))
    w0 = np.empty(n)
    w1 = np.empty(n, np.complex128)
    dZ = np.empty(3 * n)
    sc = np.empty(n)
    sc3 = np.empty(3 * n)
    err = np.empty(n)
    ynew = np.empty(n)
    have_jac = False
    h_lu = -1.0
    have_prev = False
    h_prev = 0.0
    eta = 1.0
    n_acc = n_rej = n_f = n_j = n_lu = 0
    h = tg[1] - tg[0]
    for k in range(tg.shape[0] - 1):
        ta = tg[k]
        tb = tg[k + 1]
        for i in range(ni):
            ua[i] = U[i, k]
            du[i] = (U[i, k + 1] - U[i, k]) / (tb - ta)
        t = ta
        rejected = False
        first = True
        while True:
            hs = tb - t
            if h < hs and t + 1.05 * h < tb:
                hs = h
            last = hs == tb - t
            # f and (if needed) J at the step start
            _u_at(ua, du, t - ta, uu)
            rhs(y, uu, prog, feed, prm, yw, uw, f0)
            n_f += 1
            jac_fresh = not have_jac
            if not have_jac:
                fd_jacobian(y, uu, prog, feed, prm, yw, uw, f0, 1.5e-8, scale_typ, xt, ft, J)
                n_f += n
                n_j += 1
                have_jac = True
                h_lu = -1.0
            # the LU only steers Newton: reuse it while the step is within 10-20 %
            if not (0.9 * h_lu <= hs <= 1.2 * h_lu):
                for i in range(n):
                    for j in range(n):
                        LR[i, j] = -J[i, j]
                        LC[i, j] = -J[i, j]
                    LR[i, i] += MU_R / hs
                    LC[i, i] += MU_C / hs
                ok_r = _lu(LR, pr)
                ok_c = _lu(LC, pc)
                n_lu += 1
                if not (ok_r and ok_c):
                    h_lu = -1.0
                    h = 0.5 * hs
                    have_jac = False
                    if h < 1e-14 * max(1.0, abs(t)):
                        return STEP_TOO_SMALL, k, n_acc, n_rej, n_f, n_j, n_lu
                    continue
                h_lu = hs
            for i in range(n):
                sc[i] = atol[i] + rtol * abs(y[i])
                sc3[i] = sc[i]
                sc3[n + i] = sc[i]
                sc3[2 * n + i] = sc[i]
            # initial stages: the previous step's collocation polynomial, extrapolated
            if have_prev:
                r = hs / h_prev
                for s in range(3):
                    si = 1.0 + C[s] * r
                    # Lagrange weights on nodes (0, c0, c1, 1), value 0 at node 0
                    l0 = si * (si - C[1]) * (si - 1.0) / (C[0] * (C[0] - C[1]) * (C[0] - 1.0))
                    l1 = si * (si - C[0]) * (si - 1.0) / (C[1] * (C[1] - C[0]) * (C[1] - 1.0))
                    l2 = si * (si - C[0]) * (si - C[1]) / (1.0 * (1.0 - C[0]) * (1.0 - C[1]))
                    for i in range(n):
                        Z[s, i] = l0 * Zp[0, i] + l1 * Zp[1, i] + l2 * Zp[2, i] - Zp[2, i]
            else:
                for s in range(3):
                    for i in range(n):
                        Z[s, i] = 0.0
            # simplified Newton
            converged = False
            finite = True
            dn_old = 0.0
            theta = 0.0
            for it in range(8):
                for s in range(3):
                    for i in range(n):
                        xt[i] = y[i] + Z[s, i]
                    _u_at(ua, du, t + C[s] * hs - ta, uu)
                    rhs(xt, uu, prog, feed, prm, yw, uw, ft)
                    for i in range(n):
                        F[s, i] = ft[i]
                n_f += 3
                for s in range(3):
                    for i in range(n):
                        R[s, i] = (
                            AINV[s, 0] * Z[0, i] + AINV[s, 1] * Z[1, i] + AINV[s, 2] * Z[2, i]
                        ) / hs - F[s, i]
                for i in range(n):
                    w0[i] = -(VI0R[0] * R[0, i] + VI0R[1] * R[1, i] + VI0R[2] * R[2, i])
                    w1[i] = -(VI1[0] * R[0, i] + VI1[1] * R[1, i] + VI1[2] * R[2, i])
                _lu_solve(LR, pr, w0)
                _lu_solve(LC, pc, w1)
                for s in range(3):
                    for i in range(n):
                        dz = V0R[s] * w0[i] + 2.0 * (V1[s] * w1[i]).real
                        dZ[s * n + i] = dz
                        Z[s, i] += dz
                dn = _rms(dZ, sc3)
                if not (dn == dn) or dn > 1e300:
                    finite = False
                    break
                if it > 0:
                    theta = dn / dn_old
                    if theta >= 0.99:
                        break
                    eta = theta / (1.0 - theta)
                    if theta ** (7 - it) / (1.0 - theta) * dn > newton_tol:
                        break
                else:
                    eta = max(eta, 1e-16) ** 0.8
                if eta * dn <= newton_tol:
                    converged = True
                    break
                dn_old = dn
            if not converged:
                n_rej += 1
                rejected = True
                if finite and not jac_fresh:
                    # an old Jacobian: retry the same step with a fresh one
                    have_jac = False
                    continue
                h = 0.5 * hs
                have_prev = False
                if h < 1e-14 * max(1.0, abs(t)):
                    status = STEP_TOO_SMALL if finite else DIVERGED
                    return status, k, n_acc, n_rej, n_f, n_j, n_lu
                continue
            # error estimate
            for i in range(n):
                ynew[i] = y[i] + Z[2, i]
                err[i] = f0[i] + (E[0] * Z[0, i] + E[1] * Z[1, i] + E[2] * Z[2, i]) / hs
                sc[i] = atol[i] + rtol * max(abs(y[i]), abs(ynew[i]))
            _lu_solve(LR, pr, err)
            en = _rms(err, sc)
            if en > 1.0 and (first or rejected):
                for i in range(n):
                    xt[i] = y[i] + err[i]
                _u_at(ua, du, t - ta, uu)
                rhs(xt, uu, prog, feed, prm, yw, uw, ft)
                n_f += 1
                for i in range(n):
                    err[i] = ft[i] + (E[0] * Z[0, i] + E[1] * Z[1, i] + E[2] * Z[2, i]) / hs
                _lu_solve(LR, pr, err)
                en = _rms(err, sc)
            if not (en == en):
                en = 1e10
            fac = 0.9 * max(en, 1e-10) ** -0.25
            if en > 1.0:
                n_rej += 1
                h = hs * max(0.2, fac)
                rejected = True
                have_prev = False
                if h < 1e-14 * max(1.0, abs(t)):
                    return STEP_TOO_SMALL, k, n_acc, n_rej, n_f, n_j, n_lu
                continue
            # accept
            n_acc += 1
            if n_acc > max_steps:
                return STEP_TOO_SMALL, k, n_acc, n_rej, n_f, n_j, n_lu
            for i in range(n):
                y[i] = ynew[i]
                Zp[0, i] = Z[0, i]
                Zp[1, i] = Z[1, i]
                Zp[2, i] = Z[2, i]
            have_prev = True
            h_prev = hs
            fac = min(10.0, max(0.2, fac))
            if rejected:
                fac = min(fac, 1.0)
            h_new = hs * fac
            if theta > JAC_THETA:
                have_jac = False
            if have_jac and 1.0 <= h_new / hs <= 1.2:
                h_new = hs
            if last:
                # keep the step the error asked for; the interval only truncated this one
                h = max(h_new, h) if fac > 1.0 else h_new
                for i in range(n):
                    if not (abs(y[i]) <= 1e9 * scale_typ[i]):
                        X[:, k + 1] = y
                        return DIVERGED, k + 1, n_acc, n_rej, n_f, n_j, n_lu
                break
            h = h_new
            t = t + hs
            rejected = False
            first = False
        X[:, k + 1] = y
    return OK, tg.shape[0] - 1, n_acc, n_rej, n_f, n_j, n_lu


@nb.njit(cache=True)
def outputs_on_grid(X, U, prog, feed, outs, prm, ny, nu, Y):
    """System outputs at every grid point (inputs at their sample values)."""
    yw = np.empty(ny)
    uw = np.empty(nu)
    o = np.empty(Y.shape[0])
    for k in range(X.shape[1]):
        outputs(X[:, k].copy(), U[:, k].copy(), prog, feed, outs, prm, yw, uw, o)
        Y[:, k] = o
