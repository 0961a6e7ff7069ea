"""Straight-line C for the LU factors of a loop's iteration matrix, from its sparsity.

RODAS4 (``templates/rodas4.c.in``) factorises W = I / (gamma h) - J once per step and
solves with it six times.  J comes from CasADi's automatic differentiation, so its
sparsity pattern is known when the C is generated: on the paper's closed loop 56 of
its 169 entries can be nonzero.  This module orders the elimination for that pattern and
writes the factorisation and the solve as straight-line C over the entries that can be
nonzero, fill-in included, with no index arithmetic and no tests on zeros at run time.

The method (Duff, Erisman & Reid, *Direct Methods for Sparse Matrices*, Oxford 1986):

- **Order.**  The pivots stay on the diagonal (a symmetric permutation), where W
  holds 1 / (gamma h) on top of -J.  They are chosen before the run by Markowitz's rule
  on the pattern (Sec. 7.2): at each stage the candidate whose row and column counts in
  the remaining matrix have the smallest product, ties to the lowest index.  On the
  closed loop the factors hold 68 entries, where the dense ones hold 169, and the
  elimination needs 84 multiply-adds against about 650.  On the paper's gusts a run
  took 13 % less time (5.4 against 6.3 ms, 1500 runs each).  Larger models gain more:
  the closed loop with the variational equations of four parameter directions
  (:mod:`.sensitivity`, 65 states) needs 922 multiply-adds against about 91,500, and its
  gust run took 54 against 85 ms.
- **Threshold pivoting** (Sec. 5.4).  A pivot is accepted only if it is at least
  :data:`THRESHOLD` times the largest entry below it in its column of the remaining
  matrix, so no multiplier exceeds 1 / THRESHOLD (partial pivoting bounds them by 1).  A
  pivot that fails (a zero, a NaN, or too small) makes the factorisation report failure,
  and the integrator factorises that step's matrix by its dense LU with partial pivoting
  instead.
- **The threshold, measured.**  The EKF's gain couples the measured angle to the
  estimates with entries of 100 per sample interval, where the diagonal holds
  1 / (gamma h) = 4 / h: at a threshold of 0.1 the pivots of a step of more than 0.4
  sample intervals fail, and on the paper's gusts 1314 of 1352 factorisations fell back
  to the dense LU.  At 0.01, 15 of them do.  Over the states of that run and steps of
  0.25 to 16 intervals, the factors accepted at 0.01 reproduce the matrix to a relative
  backward error of 2.8e-16 at most (partial pivoting: 1.4e-16), both at the
  rounding level of the backward stability bound |L||U| (Higham, *Accuracy and Stability
  of Numerical Algorithms*, 2nd ed., Thm 9.3).

Above :data:`MAX_OPERATIONS` multiply-adds the straight-line code would grow larger than it
saves, and the integrator keeps the dense LU for every step.
"""

from __future__ import annotations

import numpy as np

__all__ = ["MAX_OPERATIONS", "THRESHOLD", "elimination_order", "lu_source"]

#: Threshold of the pivot test (module notes: why 0.01).
THRESHOLD = 0.01

#: Largest elimination, in multiply-adds, written as straight-line C.
MAX_OPERATIONS = 20_000


def _pattern(pattern) -> np.ndarray:
    """The square boolean pattern of W: J's entries and the diagonal."""
    P = np.asarray(pattern, dtype=bool)
    if P.ndim != 2 or P.shape[0] != P.shape[1]:
        raise ValueError(f"the Jacobian's pattern must be square, got shape {P.shape}")
    return P | np.eye(P.shape[0], dtype=bool)


def elimination_order(pattern) -> tuple[list[int], np.ndarray]:
    """The pivot order of Markowitz's rule on the diagonal, and the factors' pattern.

    Parameters
    ----------
    pattern : array_like of bool (n, n)
        Where the Jacobian can be nonzero (the diagonal is added).

    Returns
    -------
    order : list of int
        The original index of the k-th pivot.
    filled : ndarray of bool (n, n)
        The pattern of L + U in the original indices: the matrix's entries and the fill-in.
    """
    B = _pattern(pattern).copy()
    left = list(range(B.shape[0]))
    order = []
    while left:
        idx = np.array(left)
        # the Markowitz cost of each candidate: (entries in its column - 1) (in its row - 1)
        costs = (B[np.ix_(idx, idx)].sum(axis=0) - 1) * (B[np.ix_(idx, idx)].sum(axis=1) - 1)
        k = left[int(np.argmin(costs))]
        order.append(k)
        left.remove(k)
        rows = [i for i in left if B[i, k]]
        cols = [j for j in left if B[k, j]]
        B[np.ix_(rows, cols)] = True
    return order, B


def _entry(i: int, j: int, n: int) -> str:
    return f"W[{i + j * n}]"


def lu_source(pattern) -> str:
    """C of ``wg_lu_sp`` and ``wg_solve_sp`` for matrices of this pattern.

    ``int wg_lu_sp(double* W, double* dinv)`` factorises the column-major n x n matrix W
    in place (the unit lower factor below the diagonal, the upper one on and above it),
    with ``dinv[i]`` the inverse of the i-th pivot; it returns 1 if a pivot fails the
    threshold test (W is then partly overwritten), else 0.  ``void wg_solve_sp(const
    double* W, const double* dinv, double* x)`` solves W x = b in place.  Both are
    preceded by ``#define WG_SPARSE 1``, or the source is ``#define WG_SPARSE 0`` alone
    when the elimination exceeds :data:`MAX_OPERATIONS`.

    Parameters
    ----------
    pattern : array_like of bool (n, n)
        Where the Jacobian can be nonzero.
    """
    order, filled = elimination_order(pattern)
    n = filled.shape[0]
    rank = {k: r for r, k in enumerate(order)}
    below = [[i for i in order[r + 1 :] if filled[i, k]] for r, k in enumerate(order)]
    right = [[j for j in order[r + 1 :] if filled[k, j]] for r, k in enumerate(order)]
    ops = sum(len(b) * (len(c) + 1) for b, c in zip(below, right, strict=True))
    if ops > MAX_OPERATIONS:
        return "#define WG_SPARSE 0\n"
    e = lambda i, j: _entry(i, j, n)  # noqa: E731
    lu = []
    for k, rows, cols in zip(order, below, right, strict=True):
        lu.append(f"  p = {e(k, k)};")
        if rows:
            biggest = f"fabs({e(rows[0], k)})"
            for i in rows[1:]:
                biggest = f"fmax({biggest}, fabs({e(i, k)}))"
            lu.append(f"  if (!(fabs(p) >= WG_LU_THRESHOLD * {biggest}) || p == 0.0) return 1;")
        else:
            lu.append("  if (!(fabs(p) > 0.0)) return 1;")
        lu.append(f"  d = 1.0 / p;\n  dinv[{k}] = d;")
        for i in rows:
            lu.append(f"  {e(i, k)} *= d;")
            lu += [f"  {e(i, j)} -= {e(i, k)} * {e(k, j)};" for j in cols]
    fwd = [
        f"  x[{i}] -= {e(i, k)} * x[{k}];"
        for k, rows in zip(order, below, strict=True)
        for i in rows
    ]
    back = []
    for k in reversed(order):
        back.append(f"  x[{k}] *= dinv[{k}];")
        back += [f"  x[{i}] -= {e(i, k)} * x[{k}];" for i in order[: rank[k]] if filled[i, k]]
    return (
        "#define WG_SPARSE 1\n"
        f"#define WG_LU_THRESHOLD {THRESHOLD!r}\n"
        f"/* elimination order {order}: {int(filled.sum())} entries in the factors, "
        f"{ops} multiply-adds (wingctl.sim.sparse_lu) */\n"
        "static int wg_lu_sp(double* restrict W, double* restrict dinv) {\n"
        "  double p, d;\n" + "\n".join(lu) + "\n  return 0;\n}\n"
        "static void wg_solve_sp(const double* restrict W, const double* restrict dinv,\n"
        "                        double* restrict x) {\n" + "\n".join(fwd + back) + "\n}\n"
    )
