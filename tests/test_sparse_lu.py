"""The straight-line sparse LU of RODAS4's iteration matrix (wingctl.sim.sparse_lu): the
generated C against numpy's solve, its threshold test, and the integrator with its dense
fallback against a closed form."""

from __future__ import annotations

import ctypes
import subprocess

import control as ct
import numpy as np
import pytest
import scipy.linalg as sl

import wingctl
from wingctl.blocks import Block, Signal, define
from wingctl.sim.compiler import compiler
from wingctl.sim.group_function import packed_parameters
from wingctl.sim.rodas import _functions
from wingctl.sim.sparse_lu import MAX_OPERATIONS, THRESHOLD, elimination_order, lu_source
from wingctl.system import loop_model

needs_cc = pytest.mark.skipif(compiler() is None, reason="needs a C compiler")


def _compiled(tmp_path, pattern):
    """The generated wg_lu_sp and wg_solve_sp of ``pattern``, loaded with ctypes."""
    src = tmp_path / "lu.c"
    src.write_text(
        "#include <math.h>\n"
        + lu_source(pattern)
        + "int t_lu(double* W, double* d) { return wg_lu_sp(W, d); }\n"
        + "void t_solve(const double* W, const double* d, double* x) { wg_solve_sp(W, d, x); }\n"
    )
    lib = tmp_path / "lu.so"
    subprocess.run([compiler(), "-O2", "-shared", "-fPIC", "-o", lib, src], check=True)
    so = ctypes.CDLL(str(lib))
    ptr = ctypes.POINTER(ctypes.c_double)
    so.t_lu.argtypes, so.t_lu.restype = [ptr, ptr], ctypes.c_int
    so.t_solve.argtypes, so.t_solve.restype = [ptr, ptr, ptr], None
    return so


def _p(a: np.ndarray):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def _factor_and_solve(so, W: np.ndarray, b: np.ndarray):
    """(return code, x) of the C on the matrix W (row-major numpy, passed column-major)."""
    n = W.shape[0]
    A = np.asfortranarray(W).ravel(order="F").copy()
    d, x = np.zeros(n), b.copy()
    code = so.t_lu(_p(A), _p(d))
    if code == 0:
        so.t_solve(_p(A), _p(d), _p(x))
    return code, x


#: The paper's closed loop's Jacobian pattern (13 states; 56 entries).
LOOP = """
xx...x......x
..x..........
xxx..........
.x.xx.x......
xx.xxx.x.....
.x.x.x..x....
......xx.....
x..xxxxxxx...
......x.x.x..
x..xxx.x.xx..
x..xxx.xx.xx.
........x..x.
.x.x.x......x
"""


def _pattern(text: str) -> np.ndarray:
    return np.array([[c == "x" for c in row] for row in text.split()])


def test_the_factors_hold_the_matrix_and_no_fill_on_a_tridiagonal_pattern():
    """The factors' pattern contains the matrix's and its diagonal; a tridiagonal
    matrix has an elimination order without fill (eliminate from one end), which
    Markowitz's rule finds."""
    P = _pattern(LOOP)
    order, filled = elimination_order(P)
    assert sorted(order) == list(range(13))
    assert np.all(filled[P]) and np.all(np.diag(filled))
    n = 9
    tri = np.eye(n, k=-1, dtype=bool) | np.eye(n, k=1, dtype=bool)
    _, f = elimination_order(tri)
    assert np.array_equal(f, tri | np.eye(n, dtype=bool))


def test_a_large_elimination_keeps_the_dense_lu_and_a_bad_pattern_is_refused():
    """Straight-line code for a dense 40 x 40 matrix (about 21,000 multiply-adds)
    would exceed MAX_OPERATIONS; the source then only says so."""
    assert 40**3 // 3 > MAX_OPERATIONS
    assert lu_source(np.ones((40, 40), bool)) == "#define WG_SPARSE 0\n"
    with pytest.raises(ValueError, match="square"):
        lu_source(np.ones((3, 4), bool))


@needs_cc
@pytest.mark.parametrize("text", [LOOP, "xxx xxx xxx", "x.. .x. ..x"])
def test_the_generated_solve_matches_numpy_on_random_matrices(tmp_path, text):
    """Random matrices of the pattern with a dominant diagonal (every pivot passes the
    threshold test): the solution agrees with LAPACK's to 1e-12 relative (both are
    backward stable; the matrices' condition numbers are below 1e3)."""
    P = _pattern(text)
    so = _compiled(tmp_path, P)
    rng = np.random.default_rng(1)
    n = P.shape[0]
    for _ in range(50):
        W = np.where(P, rng.normal(size=P.shape), 0.0)
        W[np.diag_indices(n)] = 3.0 * n + rng.random(n)
        b = rng.normal(size=n)
        code, x = _factor_and_solve(so, W, b)
        assert code == 0
        want = np.linalg.solve(W, b)
        assert np.linalg.cond(W) < 1e3
        assert np.max(np.abs(x - want)) < 1e-12 * np.max(np.abs(want))


@needs_cc
def test_a_pivot_below_the_threshold_or_not_finite_is_reported(tmp_path):
    """[[d, 1], [1, 1]] eliminated from its first entry: the pivot d must be at least
    THRESHOLD times the 1 below it.  Just above it passes (and solves exactly), just below
    it, at zero or NaN, the factorisation reports failure."""
    so = _compiled(tmp_path, np.ones((2, 2), bool))
    b = np.array([1.0, 2.0])
    d_ok = 1.01 * THRESHOLD
    code, x = _factor_and_solve(so, np.array([[d_ok, 1.0], [1.0, 1.0]]), b)
    assert code == 0
    assert np.allclose(x, np.linalg.solve([[d_ok, 1.0], [1.0, 1.0]], b), rtol=1e-14)
    for d in (0.99 * THRESHOLD, 0.0, np.nan):
        assert _factor_and_solve(so, np.array([[d, 1.0], [1.0, 1.0]]), b)[0] == 1


def _oscillator(k: float, c: float, b: float) -> ct.InterconnectedSystem:
    """q'' + c q' + k q = b r + w with a lag r' = q - r, as a three-state block (q, v, r),
    output q."""
    blk = Block(
        define(
            "oscillator",
            inputs=[Signal("w", "1", "input")],
            outputs=[Signal("y", "1", "position")],
            states=[
                Signal("q", "1", "position"),
                Signal("v", "1", "velocity"),
                Signal("r", "1", "lagged position"),
            ],
            params={},
            equations=lambda s: (
                {
                    "q": s.x.v,
                    "v": -k * s.x.q - c * s.x.v + b * s.x.r + s.u.w,
                    "r": s.x.q - s.x.r,
                },
                {"y": s.x.q},
            ),
            rest=lambda inputs, outputs: [0.0, 0.0, 0.0],
        )
    )
    return ct.interconnect(
        [blk], inputs=["w"], outputs=["y"], states=list(blk.state_labels), name="osc"
    )


@needs_cc
@pytest.mark.parametrize("rtol", [1e-6, 1e-8])
def test_the_integrator_with_its_dense_fallback_meets_the_closed_form(tmp_path, rtol):
    """q'' + 1001 q' + 1000 q = 10 r, r' = q - r (modes -1000, -0.90 and -1.10 s^-1) for
    20 s at 100 Hz, from q = 1.  Markowitz's order eliminates r first, which changes the
    (v, q) entry of W = I / (gamma h) - J, then q, whose pivot, about 4/h (h in sample
    intervals), fails the threshold test against the 10 below it once h exceeds
    4 / (10 THRESHOLD) = 40 intervals, as the generated LU of the loop's own Jacobian
    shows.  The slow modes' steps grow past that, so both LUs run.  The result is the
    matrix exponential's to 10 rtol (the system contracts: the global error stays a
    small multiple of the local tolerance).  This checks the integration, not each
    factorisation: a Rosenbrock method with an inexact W still converges (as a
    W-method, with its error estimate), so the factors are checked on their own above."""
    k, c, b = 1000.0, 1001.0, 10.0
    loop = _oscillator(k, c, b)
    lm = loop_model(loop)
    fns, pattern = _functions(lm, "t_osc")
    assert elimination_order(pattern)[0] == [2, 0, 1]
    pp = packed_parameters(lm.p0, lm.scales)
    J = np.array(fns[1]([1.0, 0.0, 0.0], 0.0, 0.0, [], pp, 0.01)[1])
    A = np.array([[0.0, 1.0, 0.0], [-k, -c, b], [1.0, 0.0, -1.0]])
    assert np.allclose(J, 0.01 * A)
    so = _compiled(tmp_path, pattern)
    for h, code in ((1.0, 0), (39.0, 0), (41.0, 1), (200.0, 1)):
        W = np.eye(3) / (0.25 * h) - J
        assert _factor_and_solve(so, W, np.ones(3))[0] == code
    t = np.linspace(0.0, 20.0, 2001)
    r = wingctl.simulate(loop, t, {"w": 0.0}, {"q": 1.0, "v": 0.0, "r": 0.0}, rtol=rtol)
    exact = np.array([(sl.expm(A * s) @ [1.0, 0.0, 0.0])[0] for s in t])
    assert np.max(np.abs(np.asarray(r.outputs).ravel() - exact)) < 10.0 * rtol


@needs_cc
def test_a_loop_too_large_for_straight_line_code_runs_on_the_dense_lu(monkeypatch, tmp_path):
    """With the straight-line limit at zero the generated source keeps only the dense LU
    (WG_SPARSE 0, the path of loops whose elimination exceeds MAX_OPERATIONS), and the
    integration meets the same closed form."""
    import wingctl.sim.sparse_lu as sparse_lu

    monkeypatch.setattr(sparse_lu, "MAX_OPERATIONS", 0)
    monkeypatch.setenv("WINGCTL_CACHE", str(tmp_path))
    k, c, b = 1000.0, 1001.0, 9.0  # another loop than above: its own compiled functions
    loop = _oscillator(k, c, b)
    assert lu_source(_functions(loop_model(loop), "t_dense")[1]) == "#define WG_SPARSE 0\n"
    t = np.linspace(0.0, 20.0, 2001)
    r = wingctl.simulate(loop, t, {"w": 0.0}, {"q": 1.0, "v": 0.0, "r": 0.0}, rtol=1e-6)
    A = np.array([[0.0, 1.0, 0.0], [-k, -c, b], [1.0, 0.0, -1.0]])
    exact = np.array([(sl.expm(A * s) @ [1.0, 0.0, 0.0])[0] for s in t])
    assert np.max(np.abs(np.asarray(r.outputs).ravel() - exact)) < 1e-5
