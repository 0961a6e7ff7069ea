"""A loop's runs integrated by RODAS4 in C (``solver="rodas4"``).

The grouping and the layouts of :mod:`.group_function` (groups of input samples, linear
between samples; a scaled state; tau in sample intervals), integrated by a hand-written
RODAS4 (Hairer & Wanner, *Solving Ordinary Differential Equations II*, Sec. IV.7;
``templates/rodas4.c.in``) instead of CasADi's 8-stage Rosenbrock.  The loop's equations
still come from one source: CasADi generates the C of the scaled right-hand side, its
exact Jacobian and input derivative (automatic differentiation) and the output function,
and the integrator calls them.  Why a second integrator: per step, CasADi's spends most
of its time in a sparse QR and its eight solves; RODAS4's LU of the small iteration
matrix with six solves costs a quarter of that, which more than pays for the lower
order's extra steps at the same accuracy (benchmarks/run.py).  The LU is straight-line C
for the Jacobian's sparsity pattern (:mod:`.sparse_lu`), with the dense LU where a pivot
fails its threshold test.

One plain C function integrates a list of groups and reads the run's samples where they
lie: the engine calls it through ``ctypes`` on the run's own arrays, so no group's
controls are copied out (CasADi's external-function interface takes fixed sizes only).
It writes the physical states, the outputs and their validity at every sample and stops
at the first state beyond the divergence bound.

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
from .group_function import MAX_STEPS, parameters_per_group, scaled_rhs
from .sparse_lu import lu_source

__all__ = ["MAX_STEP_RATE", "RUN_SYMBOL", "rodas_unit"]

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


#: The run function's symbol in the library (see :func:`rodas_unit`).
RUN_SYMBOL = "wingctl_rodas_run"


def rodas_unit(model: LoopModel, rtol: float, bound: float) -> CUnit:
    """The C that integrates a loop's runs by RODAS4, group by group.

    Parameters
    ----------
    model : LoopModel
        The loop's equations.
    rtol : float
        Relative tolerance, and absolute tolerance on the scaled states.
    bound : float
        A scaled state at or beyond this magnitude stops the run (divergence).

    Returns
    -------
    CUnit
        Exporting the plain C function :data:`RUN_SYMBOL` (``templates/rodas4.c.in``
        documents its arguments): it integrates a list of groups of a run's samples, each
        with the grouping and the layouts of :mod:`.group_function`, and writes the
        physical states, the outputs and their validity at the samples.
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
    head += f"\n#define WG_RTOL {float(rtol)!r}\n#define WG_BOUND {float(bound)!r}\n"
    head += f"#define WG_F {pre}_f\n#define WG_FJ {pre}_fj\n#define WG_G {pre}_g\n"
    head += lu_source(pattern)
    body = (resources.files(__package__) / "templates" / "rodas4.c.in").read_text()
    return CUnit(tuple(fns), head + body, (), (RUN_SYMBOL,))
