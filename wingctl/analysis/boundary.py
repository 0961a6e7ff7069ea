"""A SISO loop on its stability boundary: poles of ``1 + k L``, axis crossings, peak norms.

The robustness measures of :mod:`.robust` all ask where something happens
*on the stability boundary* (the imaginary axis in continuous time, the unit
circle in discrete time).  This module answers those questions algebraically,
on the state-space realisation, so nothing depends on a frequency grid:

- :func:`loop_matrices` takes a python-control system apart into
  ``(A, B, C, D, dt)`` and checks it is a SISO loop;
- :func:`continuous_equivalent` maps a discrete loop onto the imaginary axis
  by the exact inverse bilinear (Tustin) substitution
  ``z = (1 + s T/2) / (1 - s T/2)``: ``L_c(j w_c) = L(e^{j w T})`` with
  ``w_c = (2/T) tan(w T/2)``, and stable closed loops map to stable ones
  (the Cayley transform maps the unit disc onto the left half plane).  Gain,
  phase and disk margins are therefore the same, only the frequency axis is
  warped (:func:`to_physical`, :func:`to_warped`).
- :func:`axis_zeros` returns the frequencies at which the zeros of a real
  rational function lie on the imaginary axis: finite generalised
  eigenvalues of the system pencil ``[[A - sI, B], [C, D]]``.  With
  ``L(s) - L(-s)`` this gives every phase crossover (``L(jw)`` real), with
  ``1 - L(s) L(-s)`` every gain crossover (``|L(jw)| = 1``) and with
  ``g^2 - H(s) H(-s)`` every frequency at which ``|H(jw)| = g``: the
  Hamiltonian test of Boyd, Balakrishnan and Kabamba (Math. Control Signals
  Systems 2, 1989) used to certify a peak.
- :func:`axis_roots` polishes such candidates (and a grid's sign changes)
  into roots of a real function of frequency by Brent's method;
- :func:`closed_loop_poles` and :func:`is_stable` judge stability exactly,
  from the eigenvalues of the closed loop's state matrix.

Hidden (cancelled) modes of a non-minimal realisation stay eigenvalues of
the closed loop, so stability is *internal* stability; as zeros of the
pencils they appear at the hidden poles, off the axis unless a hidden pole
is on it, and every candidate is checked on the frequency response anyway.
"""

from __future__ import annotations

import math

import control as ct
import numpy as np
import scipy.linalg
from scipy.optimize import brentq

from ..errors import ParameterError

__all__ = [
    "axis_roots",
    "axis_zeros",
    "closed_loop_poles",
    "continuous_equivalent",
    "is_stable",
    "loop_matrices",
    "mirror_product",
    "response",
    "to_physical",
    "to_warped",
]

#: Relative distance from the stability boundary below which a closed-loop
#: pole counts as *on* it (not stable): about 1e6 unit roundoffs of the
#: largest pole, so a mode that is exactly marginal is never called stable.
STABILITY_RTOL = 1e-10

Matrices = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def loop_matrices(
    L: ct.StateSpace | ct.TransferFunction,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float | None]:
    """``(A, B, C, D, dt)`` of a SISO loop transfer function, checked.

    Parameters
    ----------
    L : control.StateSpace or control.TransferFunction
        SISO, continuous (``dt = 0``) or discrete with a numeric sample time
        in seconds.

    Returns
    -------
    tuple
        Float arrays A (n, n), B (n, 1), C (1, n), D (1, 1) and ``dt``: None
        for a continuous loop, else the sample time, s.

    Raises
    ------
    ParameterError
        Not a python-control LTI system, not SISO, non-finite entries, a
        discrete system with an unspecified (``True``) sample time, or
        ``D = -1`` (the closed loop ``1/(1 + L)`` is not proper).
    """
    if not isinstance(L, ct.StateSpace | ct.TransferFunction):
        raise ParameterError(
            f"loop transfer function L must be a control.StateSpace or TransferFunction, "
            f"got {type(L).__name__}"
        )
    if not L.issiso():
        raise ParameterError(
            f"loop transfer function L must be SISO, got {L.noutputs} outputs x {L.ninputs} inputs"
        )
    dt = L.dt
    if dt is True or (dt is not None and dt is not False and dt != 0 and not dt > 0):
        raise ParameterError(
            f"discrete loop L needs a numeric sample time dt > 0 s, got dt = {dt!r}"
        )
    sys = ct.ss(L) if isinstance(L, ct.TransferFunction) else L
    A, B, C, D = (np.array(m, dtype=float, ndmin=2) for m in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    A, B, C, D = A.reshape(n, n), B.reshape(n, 1), C.reshape(1, n), D.reshape(1, 1)
    if not all(np.isfinite(m).all() for m in (A, B, C, D)):
        raise ParameterError("loop transfer function L has non-finite (nan or inf) entries")
    if D[0, 0] == -1.0:
        raise ParameterError("L has D = -1: the closed loop 1/(1 + L) is not proper")
    return A, B, C, D, (float(dt) if dt else None)


def continuous_equivalent(A, B, C, D, dt: float) -> Matrices:
    """The inverse bilinear (Tustin) map of a discrete SISO system, without prewarping.

    With ``M = I + A`` (``A`` must have no eigenvalue at -1)::

        A_c = (2/T) (A - I) M^-1,   B_c = (2/sqrt(T)) M^-1 B,
        C_c = (2/sqrt(T)) C M^-1,   D_c = D - C M^-1 B,

    so that ``C_c (sI - A_c)^-1 B_c + D_c = C (zI - A)^-1 B + D`` at
    ``z = (1 + sT/2) / (1 - sT/2)``.  ``D_c`` is the loop at the Nyquist
    frequency, ``L(z = -1)``.

    Parameters
    ----------
    A, B, C, D : ndarray
        Discrete-time realisation.
    dt : float
        Sample time T, s.

    Returns
    -------
    tuple of ndarray
        Continuous-time ``(A_c, B_c, C_c, D_c)``, frequencies in warped rad/s.

    Raises
    ------
    ParameterError
        When A has an eigenvalue at z = -1 (a pole at the Nyquist frequency).
    """
    n = A.shape[0]
    M = np.eye(n) + A
    if n and np.linalg.cond(M) > 1e12:
        raise ParameterError(
            "discrete loop L has a pole at z = -1 (the Nyquist frequency); its margins on "
            "the unit circle are not defined"
        )
    Mi = np.linalg.inv(M) if n else M
    r = 2.0 / math.sqrt(dt)
    return (2.0 / dt) * (A - np.eye(n)) @ Mi, r * Mi @ B, r * C @ Mi, D - C @ Mi @ B


def to_physical(w_c, dt: float | None):
    """Warped (continuous-equivalent) frequency -> physical frequency, rad/s."""
    if dt is None:
        return w_c
    return (2.0 / dt) * np.arctan(np.asarray(w_c, dtype=float) * dt / 2.0)


def to_warped(w, dt: float | None):
    """Physical frequency (rad/s, below pi/dt) -> warped frequency of the equivalent."""
    if dt is None:
        return w
    return (2.0 / dt) * np.tan(np.asarray(w, dtype=float) * dt / 2.0)


def response(A, B, C, D, w) -> np.ndarray:
    """``C (j w I - A)^-1 B + D`` at each w (rad/s), complex; a linear solve per point.

    A solve rather than a modal sum, so defective or nearly repeated poles are
    harmless; ``inf`` where ``jw`` is a pole.  The points are solved as one stack
    (one LAPACK call); where a point is singular the stack falls back to point by
    point.
    """
    w = np.atleast_1d(np.asarray(w, dtype=float))
    n = A.shape[0]
    d = complex(D[0, 0])
    if n == 0:
        return np.full(w.shape, d)
    eye = np.eye(n)
    flat = w.ravel()
    try:
        M = 1j * flat[:, None, None] * eye - A
        x = np.linalg.solve(M, np.broadcast_to(B[:, :1], (flat.size, n, 1)))[..., 0]
        return (x @ C[0] + d).reshape(w.shape)
    except np.linalg.LinAlgError:
        pass
    out = np.empty(flat.shape, dtype=complex)
    for i, wi in enumerate(flat):
        try:
            x = np.linalg.solve(1j * wi * eye - A, B[:, 0])
            out[i] = C[0] @ x + d
        except np.linalg.LinAlgError:
            out[i] = complex(math.inf)
    return out.reshape(w.shape)


def mirror_product(A, B, C, D) -> Matrices:
    """A realisation of ``H(s) H(-s)`` (``|H(jw)|^2`` on the axis) of a SISO H.

    ``H(-s)`` is realised by ``(-A, -B, C, D)``; the product is the series
    connection of the two.
    """
    n = A.shape[0]
    A2 = np.block([[A, B @ C], [np.zeros((n, n)), -A]])
    B2 = np.vstack([B @ D, -B])
    C2 = np.hstack([C, D @ C])
    return A2, B2, C2, D @ D


def axis_zeros(A, B, C, D, *, rtol: float = 1e-6) -> np.ndarray:
    """Frequencies w >= 0 (rad/s) at which the SISO system has a zero at ``s = j w``.

    The zeros are the finite generalised eigenvalues of the pencil
    ``[[A, B], [C, D]] - s [[I, 0], [0, 0]]``; a zero counts as on the axis
    when ``|Re s| <= rtol * max(|s|, 1)``.  The result is a candidate list:
    callers refine each value on the frequency response and discard those
    that do not check (hidden modes, rounding).

    Parameters
    ----------
    A, B, C, D : ndarray
        Real realisation (continuous time).
    rtol : float
        Relative distance from the axis accepted.

    Returns
    -------
    ndarray
        Sorted frequencies, rad/s (0 included when s = 0 is a zero).
    """
    n = A.shape[0]
    if n == 0:
        return np.zeros(0)
    M = np.block([[A, B], [C, D]])
    N = np.zeros_like(M)
    N[:n, :n] = np.eye(n)
    a, b = scipy.linalg.eigvals(M, N, homogeneous_eigvals=True)
    scale = max(1.0, float(np.abs(M).max()))
    finite = np.abs(b) > 1e-13 * np.abs(a) / scale
    z = a[finite] / b[finite]
    z = z[np.isfinite(z)]
    on = np.abs(z.real) <= rtol * np.maximum(np.abs(z), 1.0)
    return np.unique(np.abs(z[on].imag))


def _polish(f, w0: float, span: float = 1e-3) -> float | None:
    """A root of f near w0 > 0 by Brent's method (None when f does not change sign nearby)."""
    a, b = w0 * (1.0 - span), w0 * (1.0 + span)
    fa, fb = f(a), f(b)
    if not (np.isfinite(fa) and np.isfinite(fb)) or fa * fb > 0:
        return None
    return brentq(f, a, b, xtol=1e-14 * w0, rtol=1e-15, maxiter=200)


def axis_roots(
    f, grid: np.ndarray, candidates: np.ndarray, tol: float, values: np.ndarray | None = None
) -> list[float]:
    """Roots of a real function of frequency w > 0 (rad/s), sorted and merged.

    The sign changes of ``f`` on ``grid`` and the algebraic ``candidates``
    (e.g. :func:`axis_zeros`), each polished by Brent's method; a candidate
    without a sign change nearby is kept when ``|f| <= tol`` there (a double
    root, a tangency).  Every root returned has ``|f| <= tol``.  ``values``, when
    given, are ``f`` on the grid computed at once (a frequency response of the
    whole grid is one stacked solve).
    """
    v = np.array([f(w) for w in grid]) if values is None else np.asarray(values, dtype=float)
    ok = np.isfinite(v)
    out = []
    for i in np.flatnonzero(ok[:-1] & ok[1:] & (v[:-1] * v[1:] < 0)):
        out.append(brentq(f, grid[i], grid[i + 1], xtol=1e-14 * grid[i], rtol=1e-15))
    for w0 in candidates[candidates > 0]:
        w = _polish(f, float(w0))
        if w is None and abs(f(float(w0))) <= tol:
            w = float(w0)  # a double root (tangency): no sign change to polish on
        if w is not None:
            out.append(w)
    out = sorted(w for w in out if abs(f(w)) <= tol)
    merged: list[float] = []
    for w in out:
        if not merged or w > merged[-1] * (1.0 + 1e-7):
            merged.append(w)
    return merged


def closed_loop_poles(A, B, C, D, k: float = 1.0) -> np.ndarray:
    """Poles of ``1/(1 + k L)``: the eigenvalues of ``A - k B C / (1 + k D)``.

    Parameters
    ----------
    A, B, C, D : ndarray
        Realisation of L (either time domain).
    k : float
        Gain factor in the loop (dimensionless).

    Returns
    -------
    ndarray of complex
        rad/s (continuous) or points of the z-plane (discrete); ``inf`` when
        ``1 + k D = 0`` (the closed loop is not proper).
    """
    n = A.shape[0]
    den = 1.0 + k * D[0, 0]
    if den == 0.0:
        return np.full(max(n, 1), complex(math.inf))
    return np.linalg.eigvals(A - (k / den) * (B @ C)) if n else np.zeros(0, dtype=complex)


def is_stable(poles: np.ndarray, dt: float | None) -> bool:
    """All poles strictly inside the stability region (see :data:`STABILITY_RTOL`).

    Continuous: ``Re p < -rtol * max(1, max |p|)``; discrete:
    ``|p| < 1 - rtol``.  An empty list (a static loop) is stable.
    """
    p = np.asarray(poles, dtype=complex)
    if p.size == 0:
        return True
    if not np.isfinite(p).all():
        return False
    if dt is None:
        return bool(np.all(p.real < -STABILITY_RTOL * max(1.0, float(np.abs(p).max()))))
    return bool(np.all(np.abs(p) < 1.0 - STABILITY_RTOL))
