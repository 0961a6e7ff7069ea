"""The function that integrates one group of input samples of a loop, written as CasADi.

:func:`batch_function` builds, from a loop's composed equations, a CasADi
Function advancing the loop's (scaled) state over one group of G sample
intervals and returning the states, outputs and output validity at the G sample
times, chained over a batch of groups (``mapaccum``).  The engine
(:mod:`.engine`) explains the grouping; the integrator is CasADi's
``rosenbrock`` or SUNDIALS ``cvodes``.

Controls of a group, in order: the group's start time and sample spacing h, the
G + 1 input samples (sample by sample), the group's interval mask (constant
within a group) and the G sample masks.  A group with h = 0 is padding: it keeps
the state and costs neither integration nor outputs.

Parameters of a group, pp = [p; sig; 1 / sig] (:func:`packed_parameters`): the block
parameters, the state scales and their inverses.  The inverses are there so that the
scaled right-hand side multiplies where it would divide: CasADi keeps every division of
the expression graph, and dividing each entry of the Jacobian by its row's scale cost
an eighth of its evaluation (72 divisions of the closed loop's 121; measured with both
versions interleaved in one process).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..system.compose import LoopModel

__all__ = [
    "MAX_STEPS",
    "batch_function",
    "controls_per_group",
    "packed_parameters",
    "padding_controls",
    "parameters_per_group",
    "scaled_rhs",
]

#: Steps allowed within one sample interval before the integration counts as failed: a
#: healthy run takes a few (the solver steps over many samples at once), a run stuck at
#: a discontinuity or a blow-up would take the solver's default 10,000, about 0.1 s each.
MAX_STEPS = 1000


def controls_per_group(model: LoopModel, G: int) -> int:
    """Controls of one group of G intervals (module notes)."""
    nu, nm = int(model.u.numel()), int(model.m.numel())
    return 2 + nu * (G + 1) + nm * (G + 1)


def padding_controls(model: LoopModel, G: int) -> np.ndarray:
    """The controls of a padding group of G intervals: h = 0 (the batch skips it) and every
    mask set, so that nothing would read a sample."""
    nu = int(model.u.numel())
    c = np.zeros(controls_per_group(model, G))
    c[2 + nu * (G + 1) :] = 1.0
    return c


def parameters_per_group(model: LoopModel) -> int:
    """Length of a group's parameters pp (module notes)."""
    return int(model.p.numel()) + 2 * model.nstates


def packed_parameters(p: np.ndarray, sig: np.ndarray) -> np.ndarray:
    """A group's parameters pp = [p; sig; 1 / sig] (module notes)."""
    sig = np.asarray(sig, dtype=float)
    return np.concatenate((np.asarray(p, dtype=float).ravel(), sig, 1.0 / sig))


def _head(v, k: int):
    """The first k entries of a column (CasADi slices a 1 x 1 column to 1 x 0 for k = 0)."""
    return v[:k] if k else type(v)(0, 1)


def scaled_rhs(model: LoopModel, z, u, m, pp, h):
    """The loop's right-hand side in the integrators' variables: h f(sig z, u, m, p) / sig,
    for the scaled state z, the time tau in sample intervals of h seconds and
    pp = [p; sig; 1 / sig] (module notes)."""
    npar, n = int(model.p.numel()), model.nstates
    p, sig, inv = _head(pp, npar), pp[npar : npar + n], pp[npar + n : npar + 2 * n]
    f = ca.substitute(
        model.dx, ca.vertcat(model.x, model.u, model.m, model.p), ca.vertcat(sig * z, u, m, p)
    )
    return h * f * inv


def batch_function(
    model: LoopModel, G: int, affine: bool, rtol: float, solver: str, batch: int
) -> ca.Function:
    """``batch`` groups of G intervals, chained: (z0, controls, parameters) -> (z_end, X,
    Y, V).

    Parameters
    ----------
    model : LoopModel
        The loop's equations.
    G : int
        Intervals per group.
    affine : bool
        The inputs are affine over the group: the right-hand side uses the end samples
        only (the engine's affine groups).
    rtol : float
        Relative tolerance, and absolute tolerance on the scaled states.
    solver : {"rosenbrock", "cvodes"}
        The CasADi integrator.
    batch : int
        Groups per call.
    """
    lm = model
    n, nu, nm = lm.nstates, int(lm.u.numel()), int(lm.m.numel())
    npar = int(lm.p.numel())
    tau = ca.SX.sym("tau")
    z = ca.SX.sym("z", n)
    c = ca.SX.sym("c", controls_per_group(lm, G))
    pp = ca.SX.sym("pp", parameters_per_group(lm))
    h = c[1]
    U = ca.reshape(c[2 : 2 + nu * (G + 1)], nu, G + 1)
    # the masks are constant within a group (a change of mask ends a group)
    m = c[2 + nu * (G + 1) : 2 + nu * (G + 1) + nm]
    if G == 1 or affine:
        u = U[:, 0] + (tau / G) * (U[:, G] - U[:, 0])
    else:
        j = ca.fmin(ca.fmax(ca.floor(tau), 0), G - 1)
        fr = tau - j
        u = ca.SX.zeros(nu)
        for k in range(G):
            u = u + (j == k) * (U[:, k] + fr * (U[:, k + 1] - U[:, k]))
    dae = {"x": z, "t": tau, "p": ca.vertcat(c, pp), "ode": scaled_rhs(lm, z, u, m, pp, h)}
    opts = {"reltol": rtol, "abstol": rtol}
    if solver == "rosenbrock":
        # the first step of a group spans four samples: CasADi's default guess starts at
        # 1e-6 samples when the state is at rest and needs about ten steps per group to
        # grow back (3x slower); the whole group as a first step passes the error test
        # with a larger real error (measured on the paper's gusts, benchmarks/run.py)
        opts["step0"] = min(float(G), 4.0)
        opts["max_num_steps"] = MAX_STEPS
    if solver == "cvodes":
        opts["max_num_steps"] = 100000
    kind = "a" if affine else ""
    integ = ca.integrator(f"integ{kind}{G}", solver, dae, 0.0, list(range(1, G + 1)), opts)
    x0 = ca.MX.sym("x0", n)
    cm = ca.MX.sym("c", controls_per_group(lm, G))
    pm = ca.MX.sym("pp", parameters_per_group(lm))
    X = integ(x0=x0, p=ca.vertcat(cm, pm))["xf"]
    # the loop's outputs at the group's G sample times, from the physical states, the
    # input samples and the sample masks
    ny = int(lm.y.numel())
    off = 2 + nu * (G + 1) + nm
    Us = ca.reshape(cm[2 + nu : 2 + nu * (G + 1)], nu, G)
    Ms = ca.reshape(cm[off:], nm, G)
    g = lm.function("g").map(G)
    Y, V = g(X * ca.repmat(pm[npar : npar + n], 1, G), Us, Ms, _head(pm, npar))
    args = [x0, cm, pm]
    run = ca.Function("run", args, [X[:, -1], X, ca.reshape(Y, ny, G), V])
    # a padding group (h = 0) is skipped: the state stays, at no integration cost
    zero = ca.MX.zeros(ny, G)
    stay = ca.Function("stay", args, [x0, ca.repmat(x0, 1, G), zero, zero])
    step = ca.Function(
        f"group{kind}{G}", args, ca.Function.if_else("pad", run, stay)(cm[1] > 0, *args)
    )
    return step.mapaccum(f"batch{kind}{G}", batch)
