"""The EKF's covariance: its six-entry state layout, validation and the Q floor.

Sigma is symmetric, so the observer propagates only its n(n+1)/2 unique
entries, the upper triangle row by row: for the paper's three states
Sigma_00, Sigma_01, Sigma_02, Sigma_11, Sigma_12, Sigma_22.  This module
converts between that layout and n x n matrices, validates the tuning
(Q symmetric positive semi-definite, R > 0, P0 symmetric positive definite)
and floors Q's eigenvalues so that Sigma stays positive definite under
numerical integration (see :data:`Q_FLOOR`).
"""

from __future__ import annotations

import math
import numbers
import warnings
from functools import lru_cache

import numpy as np

from ..errors import CovarianceWarning, ParameterError

__all__ = [
    "DEFAULT_P0",
    "Q_FLOOR",
    "certainly_positive_definite",
    "check_covariances",
    "covariance_from_states",
    "covariance_to_states",
    "floor_process_noise",
    "guarded_q",
    "smallest_covariance_eigenvalue",
    "smallest_eigenvalue",
]

#: Default initial covariance of [theta, theta_dot, alpha]: curvature known to
#: 0.02 rad (the e-skin reads it), rate to 0.5 rad/s, angle of attack to
#: 0.5 rad (about 29 deg): a wing at rest in an unknown flow.  The paper
#: gives none.
DEFAULT_P0 = np.diag([0.02**2, 0.5**2, 0.5**2])

#: Smallest eigenvalue of the process noise Q the filter integrates (units of
#: Q).  The Riccati flow keeps Sigma positive definite in exact arithmetic, but
#: with a singular Q (e.g. diag(0, 0, q), or Q = 0) the steady Sigma is
#: singular and the solver's absolute error on the covariance states (rtol times
#: their scales, :func:`wingctl.observers.ekf.covariance_scales`; with Q = 0 there is
#: no steady covariance and the scale is 1e-6, so 1e-12 at ``wingctl.simulate``'s
#: rtol 1e-6) makes it indefinite (measured: eigenvalues down to -1.1e-12 in the
#: observer test with Q = 0).  With every eigenvalue of Q at least q_floor, the
#: smallest steady eigenvalue of Sigma is about q_floor / (2 |fast pole of A|):
#: 8.2e-10 for the paper's wing (pole -610 rad/s), 2600 times the tolerance on
#: Sigma_00 (rtol 1e-6 times its scale 3.2e-7).  The paper's Q (smallest
#: eigenvalue 1e-2) is not changed.
Q_FLOOR = 1e-6


@lru_cache(maxsize=16)
def triangle(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Row and column indices of the upper triangle of an n x n matrix, row by row
    (read-only arrays, kept per n: a run's checks ask for them at every call)."""
    i, j = np.triu_indices(n)
    i.flags.writeable = j.flags.writeable = False
    return i, j


def covariance_labels(n: int) -> list[str]:
    """State names of the unique covariance entries: ``Sigma_ij`` for i <= j."""
    i, j = triangle(n)
    sep = "" if n <= 10 else "_"
    return [f"Sigma_{a}{sep}{b}" for a, b in zip(i, j, strict=True)]


def covariance_size(n_entries: int) -> int:
    """n such that n(n+1)/2 = n_entries (ValueError otherwise)."""
    n = round((float(np.sqrt(8 * n_entries + 1)) - 1) / 2)
    if n * (n + 1) // 2 != n_entries:
        raise ValueError(f"{n_entries} entries are not the upper triangle of a square matrix")
    return n


def covariance_to_states(sigma: np.ndarray) -> np.ndarray:
    """The unique entries of symmetric n x n covariance(s), in state order (last axis)."""
    sigma = np.asarray(sigma, dtype=float)
    i, j = triangle(sigma.shape[-1])
    return sigma[..., i, j]


def covariance_from_states(s: np.ndarray) -> np.ndarray:
    """Rebuild the symmetric covariance(s) from their unique entries (last axis)."""
    s = np.asarray(s, dtype=float)
    n = covariance_size(s.shape[-1])
    i, j = triangle(n)
    out = np.empty((*s.shape[:-1], n, n))
    out[..., i, j] = s
    out[..., j, i] = s
    return out


def smallest_eigenvalue(S: np.ndarray, stride: int = 32) -> tuple[float, int]:
    """The smallest eigenvalue over a series of symmetric matrices, and its index.

    Exact (LAPACK's ``eigvalsh``), but computed only where it can be the smallest:
    the eigenvalues of every ``stride``-th matrix (the anchors) bound those of the
    matrices between them, since by Weyl's inequality (Horn & Johnson, *Matrix
    Analysis*, Thm 4.3.1) |lambda_min(A) - lambda_min(B)| <= ||A - B||_2 <=
    ||A - B||_F.  A matrix whose bound lies above the smallest value found cannot
    hold the minimum and is skipped; on a covariance that moves smoothly between
    samples that is nearly all of them.  Of the rest, a matrix B for which
    B - lambda I (lambda the anchors' smallest value) is certainly positive definite
    is skipped too: a Cholesky elimination that stays positive with a margin above
    its rounding (:func:`_certainly_above`).  The Weyl bound is loose where the
    matrices move along their large eigenvalues (the EKF's angle-of-attack
    variance); the elimination is not.

    Parameters
    ----------
    S : ndarray (N, n, n)
        Symmetric matrices (as ``eigvalsh``, only the lower triangle is read).
    stride : int
        Spacing of the anchors.

    Returns
    -------
    (float, int)
        The smallest eigenvalue (units of ``S``) and the first index where it occurs.
    """
    S = np.asarray(S, dtype=float)
    i, j = triangle(S.shape[-1])
    return _screened_minimum(S[:, j, i], stride)


def smallest_covariance_eigenvalue(s: np.ndarray, stride: int = 32) -> tuple[float, int]:
    """:func:`smallest_eigenvalue` of symmetric matrices given by their unique entries.

    The same value and index, without building the N matrices: the distances and the
    elimination work on the entries (an off-diagonal one counts twice in the Frobenius
    norm), and only the anchors and the candidates left are made into matrices.

    Parameters
    ----------
    s : ndarray (N, n(n+1)/2)
        Each row the upper triangle of a symmetric matrix, row by row (the layout
        of :func:`covariance_to_states`, the EKF's covariance states).
    stride : int
        Spacing of the anchors.
    """
    return _screened_minimum(np.asarray(s, dtype=float), stride)


def _screened_minimum(s: np.ndarray, stride: int) -> tuple[float, int]:
    """The core of :func:`smallest_eigenvalue`, on the unique entries ``s`` (N, k)."""
    N = s.shape[0]
    weights = _frobenius_weights(covariance_size(s.shape[1]))
    anchors = np.arange(0, N, stride)
    lam_a = np.linalg.eigvalsh(covariance_from_states(s[anchors]))[:, 0]
    # each matrix against its nearest anchor
    near = np.minimum((np.arange(N) + stride // 2) // stride, anchors.size - 1)
    D = s - s[anchors[near]]
    dist = np.sqrt((D * D) @ weights)
    bound = lam_a[near] - dist
    best = float(lam_a.min())
    cand = np.flatnonzero(bound <= best)
    # a matrix equal to its anchor (a run at rest) has the anchor's eigenvalues exactly
    moved = cand[dist[cand] > 0.0]
    moved = moved[~_certainly_above(s[moved], best)]
    lam_m = np.linalg.eigvalsh(covariance_from_states(s[moved]))[:, 0] if moved.size else []
    rest = cand[dist[cand] == 0.0]
    idx = np.concatenate([rest, moved])
    lam = np.concatenate([lam_a[near[rest]], lam_m])
    order = np.argsort(idx, kind="stable")
    idx, lam = idx[order], lam[order]
    k = int(np.argmin(lam))
    return float(lam[k]), int(idx[k])


@lru_cache(maxsize=16)
def _frobenius_weights(n: int) -> np.ndarray:
    """Multiplicity of each unique entry in the Frobenius norm: 1 on the diagonal, 2 off it."""
    i, j = triangle(n)
    w = np.where(i == j, 1.0, 2.0)
    w.flags.writeable = False
    return w


@lru_cache(maxsize=16)
def _positions(n: int) -> np.ndarray:
    """(n, n) index of entry (a, b) in the unique-entry layout, either order."""
    i, j = triangle(n)
    pos = np.empty((n, n), dtype=int)
    pos[i, j] = pos[j, i] = np.arange(i.size)
    pos.flags.writeable = False
    return pos


def certainly_positive_definite(s: np.ndarray) -> np.ndarray:
    """Per symmetric matrix given by its unique entries ``s`` (N, n(n+1)/2), in the layout
    of :func:`covariance_to_states`: True where it is positive definite for certain, in
    exact arithmetic (an elimination with a margin above its rounding,
    :func:`_certainly_above` with mu = 0).  False means not certified: the matrix may
    still be positive definite, with an eigenvalue within rounding of zero."""
    return _certainly_above(np.asarray(s, dtype=float), 0.0)


def _certainly_above(s: np.ndarray, mu: float) -> np.ndarray:
    """Per symmetric matrix S_i, given by its unique entries ``s`` (N, n(n+1)/2) in the
    layout of :func:`covariance_to_states`: True where lambda_min(S_i) > mu for certain.

    Cholesky's elimination without square roots (LDL^T, no pivoting, vectorised over
    the matrices, on the entries of the upper triangle) of M = S_i - (mu + delta) I:
    where every pivot is positive, the computed factors are exactly those of a
    positive definite M + E with ||E||_2 <= n gamma_(n+1) ||M|| (Higham, *Accuracy
    and Stability of Numerical Algorithms*, Thm 10.3), and delta = 8 n^2 eps
    ||S_i - mu I||_F exceeds that, so S_i - mu I is positive definite in exact
    arithmetic.  A NaN is never certified.
    """
    n = covariance_size(s.shape[1])
    pos = _positions(n)
    diag = pos[np.arange(n), np.arange(n)]
    A = s.T.copy()  # one row per entry: each operation below acts on all N matrices
    A[diag] -= mu
    delta = 8.0 * n * n * np.finfo(float).eps * np.sqrt(_frobenius_weights(n) @ (A * A))
    A[diag] -= delta
    ok = np.ones(s.shape[0], bool)
    for k in range(n):
        d = A[pos[k, k]]
        ok &= d > 0.0
        inv = 1.0 / np.where(ok, d, 1.0)
        for a in range(k + 1, n):
            m = A[pos[k, a]] * inv  # the multiplier of row a
            for b in range(a, n):
                A[pos[a, b]] -= m * A[pos[k, b]]
    return ok


def _square(name: str, value, unit: str, n: int = 3) -> np.ndarray:
    """A finite n x n matrix (or its diagonal) as float array; ParameterError otherwise."""
    try:
        M = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name} must be a {n}x{n} matrix (or its {n} diagonal entries) in {unit}, "
            f"got {value!r}"
        ) from None
    if M.shape == (n,):
        M = np.diag(M)
    if M.shape != (n, n):
        raise ParameterError(
            f"{name} must be a {n}x{n} matrix (or its {n} diagonal entries) in {unit}, "
            f"got shape {M.shape}"
        )
    if not np.all(np.isfinite(M)):
        raise ParameterError(f"{name} must be finite, got {M.tolist()!r} {unit}")
    scale = max(1.0, float(np.abs(M).max()))
    if not np.allclose(M, M.T, rtol=0, atol=1e-12 * scale):
        i, j = np.unravel_index(int(np.argmax(np.abs(M - M.T))), M.shape)
        raise ParameterError(
            f"{name} must be symmetric; {name}[{i},{j}] = {float(M[i, j])!r} but "
            f"{name}[{j},{i}] = {float(M[j, i])!r}"
        )
    return 0.5 * (M + M.T)


def check_covariances(
    Q, R, P0, n: int = 3, units: tuple[str, str] | None = None
) -> tuple[np.ndarray, float, np.ndarray]:
    """Validated (Q, R, P0) of an n-state filter: Q symmetric PSD, R > 0, P0 symmetric PD.

    Raises
    ------
    ParameterError
        Naming the matrix, the entry or eigenvalue and the valid range.
    """
    uq, up = units or ("(rad^2/s, rad^2/s^3, rad^2/s)", "(rad^2, rad^2/s^2, rad^2)")
    Q = _square("Q", Q, uq, n)
    q_min = float(np.linalg.eigvalsh(Q).min())
    if q_min < -1e-12 * max(1.0, float(np.abs(Q).max())):
        raise ParameterError(
            f"Q must be positive semi-definite (eigenvalues >= 0); its smallest "
            f"eigenvalue is {q_min:.3g}"
        )
    if isinstance(R, bool) or not isinstance(R, numbers.Real):
        raise ParameterError(f"R must be a real number (rad^2 s), got {R!r}")
    R = float(R)
    if not (math.isfinite(R) and R > 0.0):
        raise ParameterError(f"R = {R!r} rad^2 s is outside its valid range (0, inf)")
    P0 = _square("P0", P0, up, n)
    p_min = float(np.linalg.eigvalsh(P0).min())
    if p_min <= 0.0:
        raise ParameterError(
            f"P0 must be positive definite (eigenvalues > 0); its smallest eigenvalue is "
            f"{p_min:.3g}"
        )
    return Q, R, P0


def floor_process_noise(Q: np.ndarray, q_floor: float = Q_FLOOR) -> np.ndarray:
    """Q with every eigenvalue below ``q_floor`` raised to ``q_floor`` (symmetric).

    Parameters
    ----------
    Q : ndarray (n, n)
        Symmetric positive semi-definite process-noise covariance.
    q_floor : float
        Smallest eigenvalue kept, in Q's units (>= 0; 0 returns Q unchanged).

    Returns
    -------
    ndarray (n, n)
        Q itself when all its eigenvalues are >= ``q_floor``, else
        ``V diag(max(lambda, q_floor)) V^T``.
    """
    lam, V = np.linalg.eigh(Q)
    if lam.min() >= q_floor:
        return Q
    out = (V * np.maximum(lam, q_floor)) @ V.T
    return 0.5 * (out + out.T)


def guarded_q(Q: np.ndarray, q_floor: float, warn: bool) -> np.ndarray:
    if isinstance(q_floor, bool) or not isinstance(q_floor, numbers.Real):
        raise ParameterError(f"q_floor must be a real number, got {q_floor!r}")
    if not (math.isfinite(q_floor) and q_floor >= 0.0):
        raise ParameterError(f"q_floor = {q_floor!r} is outside its valid range [0, inf)")
    Qf = floor_process_noise(Q, q_floor)
    if warn and Qf is not Q:
        lam = np.linalg.eigvalsh(Q)
        warnings.warn(
            f"observer Q has eigenvalue(s) {[float(f'{v:.3g}') for v in lam[lam < q_floor]]} "
            f"below q_floor = {q_floor:g}; they are raised to q_floor so that the covariance "
            "stays positive definite under numerical integration (pass q_floor=0 to use Q "
            "as given)",
            CovarianceWarning,
            stacklevel=3,
        )
    return Qf
