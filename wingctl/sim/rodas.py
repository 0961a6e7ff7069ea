"""The loop's batch functions integrated by RODAS4 in C (``solver="rodas4"``).

The same contract as :func:`.group_function.batch_function` (a batch of groups of
input samples: ``(z0, controls, parameters) -> (z_end, X, Y, V)``), but integrated by a
hand-written RODAS4 (Hairer & Wanner, *Solving Ordinary Differential Equations II*,
Sec. IV.7; ``templates/rodas4.c.in``) instead of CasADi's 8-stage Rosenbrock.  The
loop's equations still come from one source: CasADi generates the C of the scaled
right-hand side, its exact Jacobian and input derivative (automatic differentiation)
and the output function, and the integrator calls them.  Why a second integrator: per
step, CasADi's spends most of its time in a sparse QR and its eight solves; RODAS4's
LU of the small iteration matrix with six solves costs a quarter of that, which more
than pays for the lower order's extra steps at the same accuracy (benchmarks/run.py).
The LU is straight-line C for the Jacobian's sparsity pattern (:mod:`.sparse_lu`), with
the dense LU where a pivot fails its threshold test.  The functions are exported with
CasADi's external-function interface, so the engine loads and calls them like the
generated ones.

There is no virtual-machine version: without a C compiler the engine runs CasADi's
``rosenbrock`` in its virtual machine instead (other numbers, within the tolerance).

A limit shared with CasADi's method, and larger here: the samples inside a step come
from the dense output (order 3 here, 4 there), whose error the step control does not
see.  Where a stiff state follows a curved input quasi-statically, e.g. x' = -1e5 x +
w(t) with w a sampled sine, that error (1e-5 of x) does not shrink with rtol: a step
spans many samples because the end point is accurate.  On the paper's loops the samples
meet the tolerance (benchmarks/run.py measures every sample against a converged run).
"""

from __future__ import annotations

from importlib import resources

import casadi as ca
import numpy as np

from ..system.compose import LoopModel
from .compiler import CUnit
from .group_function import MAX_STEPS, controls_per_group, parameters_per_group, scaled_rhs
from .sparse_lu import lu_source

__all__ = ["MAX_STEP_RATE", "rodas_unit"]

#: Step attempts allowed per second of a sample interval, where that allows more than
#: :data:`.group_function.MAX_STEPS`: a mean step of 10 us, 1/160 of the wing's fastest
#: time constant (1/610 s).  On long sample intervals (1 s) a healthy run near a
#: saturation kink at rtol 1e-9 needs more than 1000 steps of this order-4 method.
MAX_STEP_RATE = 1e5


def _functions(lm: LoopModel, pre: str) -> tuple[list[ca.Function], np.ndarray]:
    """The generated pieces: the scaled right-hand side F(z, u, m, pp, h) = h f(sig z, u,
    m, p) / sig; (F, dF/dz dense, dF/du du) of (z, u, du, m, pp, h); and the outputs
    (y, y_valid) of (x, u, m, p).  With them, where dF/dz can be nonzero (n x n bool)."""
    n, nu, nm = lm.nstates, int(lm.u.numel()), int(lm.m.numel())
    z, u, du = ca.SX.sym("z", n), ca.SX.sym("u", nu), ca.SX.sym("du", nu)
    m, pp, h = ca.SX.sym("m", nm), ca.SX.sym("pp", parameters_per_group(lm)), ca.SX.sym("h")
    F = scaled_rhs(lm, z, u, m, pp, h)
    J = ca.jacobian(F, z)
    pattern = np.array(ca.DM(J.sparsity(), 1.0)) != 0.0
    Ft = ca.densify(ca.jtimes(F, u, du))
    y = ca.densify(lm.y)
    v = ca.densify(lm.y_valid)
    fns = [
        ca.Function(f"{pre}_f", [z, u, m, pp, h], [ca.densify(F)]),
        ca.Function(f"{pre}_fj", [z, u, du, m, pp, h], [ca.densify(F), ca.densify(J), Ft]),
        ca.Function(f"{pre}_g", [lm.x, lm.u, lm.m, lm.p], [y, v]),
    ]
    return fns, pattern


def _export(name: str, G: int, affine: bool, size: int, shapes: list[tuple[int, int]]) -> str:
    """One batch function's entry point and its CasADi external interface."""
    sp = "\n".join(
        f"static const casadi_int {name}_s{i}[3] = {{{r}, {c}, 1}};"
        for i, (r, c) in enumerate(shapes)
    )
    cases_in = " ".join(f"case {i}: return {name}_s{i};" for i in range(3))
    cases_out = " ".join(f"case {i}: return {name}_s{i + 3};" for i in range(4))
    return f"""
{sp}
CASADI_SYMBOL_EXPORT int {name}(const casadi_real** arg, casadi_real** res, casadi_int* iw,
                               casadi_real* w, int mem) {{
  (void)iw; (void)w; (void)mem;
  return wg_batch({G}, {int(affine)}, {size}, arg, res);
}}
CASADI_SYMBOL_EXPORT casadi_int {name}_n_in(void) {{ return 3; }}
CASADI_SYMBOL_EXPORT casadi_int {name}_n_out(void) {{ return 4; }}
CASADI_SYMBOL_EXPORT const casadi_int* {name}_sparsity_in(casadi_int i) {{
  switch (i) {{ {cases_in} default: return 0; }}
}}
CASADI_SYMBOL_EXPORT const casadi_int* {name}_sparsity_out(casadi_int i) {{
  switch (i) {{ {cases_out} default: return 0; }}
}}
CASADI_SYMBOL_EXPORT int {name}_work(casadi_int* sz_arg, casadi_int* sz_res,
                                    casadi_int* sz_iw, casadi_int* sz_w) {{
  if (sz_arg) *sz_arg = 3;
  if (sz_res) *sz_res = 4;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}}
"""


def rodas_unit(
    model: LoopModel, keys: list[tuple[int, bool]], sizes: list[int], rtol: float
) -> CUnit:
    """The C of a loop's batch functions, one per group shape, integrated by RODAS4.

    Parameters
    ----------
    model : LoopModel
        The loop's equations.
    keys : list of (int, bool)
        The group shapes: (intervals per group, affine).
    sizes : list of int
        Groups per call of each shape.
    rtol : float
        Relative tolerance, and absolute tolerance on the scaled states.

    Returns
    -------
    CUnit
        Exporting ``rodas{a}{G}`` for each shape (``a`` for an affine one), with the
        inputs and outputs of :func:`.group_function.batch_function`.
    """
    lm = model
    n, nu, nm = lm.nstates, int(lm.u.numel()), int(lm.m.numel())
    npar, ny = int(lm.p.numel()), int(lm.y.numel())
    pre = "wgr"
    fns, pattern = _functions(lm, pre)
    defs = {
        "WG_N": n,
        "WG_NU": nu,
        "WG_NM": nm,
        "WG_NPAR": npar,
        "WG_NY": ny,
        "WG_MAX_STEPS": MAX_STEPS,
        "WG_MAX_RATE": f"{MAX_STEP_RATE:.1f}",
        "WG_SZ_ARG": max(6, *(f.sz_arg() for f in fns)),
        "WG_SZ_RES": max(3, *(f.sz_res() for f in fns)),
        "WG_SZ_IW": max(f.sz_iw() for f in fns),
        "WG_SZ_W": max(f.sz_w() for f in fns),
    }
    head = "\n".join(f"#define {k} {v}" for k, v in defs.items())
    head += f"\n#define WG_RTOL {float(rtol)!r}\n"
    head += f"#define WG_F {pre}_f\n#define WG_FJ {pre}_fj\n#define WG_G {pre}_g\n"
    head += lu_source(pattern)
    body = (resources.files(__package__) / "templates" / "rodas4.c.in").read_text()
    names, exports = [], []
    for (G, affine), size in zip(keys, sizes, strict=True):
        name = f"rodas{'a' if affine else ''}{G}"
        nc = controls_per_group(lm, G)
        shapes = [(n, 1), (nc, size), (parameters_per_group(lm), size), (n, size)]
        shapes += [(n, G * size), (ny, G * size), (ny, G * size)]
        names.append(name)
        exports.append(_export(name, G, affine, size, shapes))
    return CUnit(tuple(fns), head + body + "".join(exports), tuple(names))
