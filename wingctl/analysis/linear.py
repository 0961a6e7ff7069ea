"""Linearisation of the loop and the linear systems cut out of it.

The paper's loop (Fig. 6) is built once more from its blocks, with its
connections *torn open* at the break points (:func:`torn_loop`, made by
:func:`wingctl.system.gust_loop` with ``open_at``).  Each torn connection
becomes an output (the signal as produced) and an input with the suffix
``_in`` (the signal as received):

==============  =============================  ===========================================
break           produced by                    received by
==============  =============================  ===========================================
``P_cmd``       ``controller.P_cmd``           ``actuator.P_cmd``
``theta_meas``  ``eskin.theta_meas``           ``observer.theta_meas``, ``controller.theta_meas``
``P_meas``      ``actuator.P``                 ``observer.P`` (the pressure sensor)
``alpha_hat``   ``observer.alpha_hat``         ``reference.alpha_hat``
``theta_ref``   ``reference.theta_ref``        ``controller.theta_ref``
==============  =============================  ===========================================

The torn loop is linearised once per operating point (:func:`linearize`): its
Jacobians come from the blocks' symbolic equations by automatic
differentiation, so they are exact (no finite-difference step).  Every linear
system the analysis needs (the closed loop, the loop broken at any break, the
curvature loop, the loop with alpha known) is obtained by closing some of the
breaks again in the linear model (:func:`close`): an exact matrix operation,
so one linearisation serves them all.  The tests check that closing every
break reproduces the linearisation of :func:`wingctl.closed_loop`, and that
python-control's own ``ct.linearize`` (central differences) agrees.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from functools import lru_cache

import control as ct
import numpy as np

from ..params import WingParams
from ..system import gust_loop, loop_model

__all__ = [
    "BREAKS",
    "close",
    "linearize",
    "select",
    "torn_loop",
]

#: The breaks the analysis tears open, in the torn loop's input order.
BREAKS = ("P_cmd", "theta_meas", "P_meas", "alpha_hat", "theta_ref")


def torn_loop(
    params: WingParams | None = None,
    Q=None,
    R: float | None = None,
    name: str = "torn_loop",
    **parts,
) -> ct.InterconnectedSystem:
    """The paper's loop with every connection of :data:`BREAKS` torn open.

    Parameters
    ----------
    params : WingParams, optional
        Default: the paper's wing, gains and limits.
    Q, R : optional
        Observer tuning, see :func:`wingctl.observer`.
    name : str
        System name.
    **parts
        Passed to :func:`wingctl.system.gust_loop` (``plant``, ``observer``,
        ``controller``, ``insert``, ...).

    Returns
    -------
    control.InterconnectedSystem
        Same blocks and state order as :func:`wingctl.closed_loop` (its states
        can be used directly).  Inputs ``F_ref``, ``alpha``, ``theta_noise``, then
        ``<break>_in`` for each break; outputs ``theta``, ``F_l``, ``P``, then each
        break's signal.  Closing every break (output ``X`` into input ``X_in``)
        gives back the closed loop.

    Examples
    --------
    >>> from wingctl.analysis import torn_loop
    >>> sys = torn_loop()
    >>> sys.input_labels[3:]
    ['P_cmd_in', 'theta_meas_in', 'P_meas_in', 'alpha_hat_in', 'theta_ref_in']
    """
    return gust_loop(
        params,
        Q=Q,
        R=R,
        open_at=list(BREAKS),
        outputs=["theta", "F_l", "P"],
        name=name,
        **parts,
    )


def linearize(
    sys: ct.InterconnectedSystem, x0, u0, *, name: str | None = None, model=None
) -> ct.StateSpace:
    """The exact linearisation of a loop of wingctl blocks, with its signal names.

    The Jacobians of the loop's composed equations
    (:func:`wingctl.system.loop_model`) by automatic differentiation: no step size,
    exact to rounding (python-control's ``ct.linearize`` takes forward differences,
    which bias the EKF's covariance rows, quadratic in Sigma, by up to 0.05 %).

    Parameters
    ----------
    sys : control.InterconnectedSystem
        A loop of wingctl blocks.
    x0, u0 : array_like
        State and input at which to linearise (need not be an equilibrium).
    name : str, optional
        Name of the result (default ``<name>_lin``).
    model : LoopModel, optional
        ``loop_model(sys)``, if already built (its compiled Jacobian is reused).

    Returns
    -------
    control.StateSpace
        With the signal and state names of ``sys``.
    """
    lm = loop_model(sys) if model is None else model
    m = np.ones(lm.m.numel())
    A, B, C, D = (
        np.array(v, dtype=float)
        for v in lm.function("jac")(np.asarray(x0, float), np.asarray(u0, float), m, lm.p0)
    )
    return _named(
        A,
        B,
        C,
        D,
        sys.input_labels,
        sys.output_labels,
        sys.state_labels,
        name or f"{sys.name}_lin",
    )


def _named(A, B, C, D, inputs, outputs, states, name) -> ct.StateSpace:
    n, m, q = A.shape[0], B.shape[1], C.shape[0]
    return ct.ss(
        np.reshape(A, (n, n)),
        np.reshape(B, (n, m)),
        np.reshape(C, (q, n)),
        np.reshape(D, (q, m)),
        inputs=list(inputs),
        outputs=list(outputs),
        states=list(states),
        name=name,
    )


def _index(labels: Sequence[str], names: Iterable[str], kind: str) -> list[int]:
    labels = list(labels)
    out = []
    for n in names:
        if n not in labels:
            raise ValueError(f"unknown {kind} {n!r}; the system's {kind}s are {labels}")
        out.append(labels.index(n))
    return out


def close(
    lin: ct.StateSpace,
    breaks: Iterable[str] = (),
    *,
    substitute: Mapping[str, str] | None = None,
    name: str | None = None,
) -> ct.StateSpace:
    """Close torn connections of a linearised :func:`torn_loop`.

    Parameters
    ----------
    lin : control.StateSpace
        A linearisation with inputs ``X_in`` and outputs ``X`` for each break.
    breaks : iterable of str
        Breaks to close: output ``X`` is fed to input ``X_in`` (unit gain, as
        in the loop), and ``X_in`` disappears from the inputs.
    substitute : mapping, optional
        ``{input: other_input}``: feed ``input`` from the external
        ``other_input`` instead (e.g. ``{"alpha_hat_in": "alpha"}``: the lift
        inversion sees the true angle of attack).
    name : str, optional
        Name of the result.

    Returns
    -------
    control.StateSpace
        Same states; the remaining inputs and all outputs, with names.
    """
    breaks = list(breaks)
    ins, outs = list(lin.input_labels), list(lin.output_labels)
    A, B, C, D = (np.array(m, dtype=float) for m in (lin.A, lin.B, lin.C, lin.D))
    for a, b in (substitute or {}).items():
        ia, ib = _index(ins, [a, b], "input")
        B[:, ib] += B[:, ia]
        D[:, ib] += D[:, ia]
    iI = _index(ins, [f"{b}_in" for b in breaks], "input")
    iO = _index(outs, breaks, "output")
    gone = set(iI) | set(_index(ins, list(substitute or {}), "input"))
    keep = [i for i in range(len(ins)) if i not in gone]
    if iI:
        # u_I = y_O = C_O x + D_O,keep u_keep + D_O,I u_I
        M = np.linalg.inv(np.eye(len(iI)) - D[np.ix_(iO, iI)])
        BI, DI = B[:, iI], D[:, iI]
        Cx = M @ C[iO]
        Du = M @ D[np.ix_(iO, keep)]
        A = A + BI @ Cx
        Bk = B[:, keep] + BI @ Du
        C = C + DI @ Cx
        Dk = D[:, keep] + DI @ Du
    else:
        Bk, Dk = B[:, keep], D[:, keep]
    return _named(
        A,
        Bk,
        C,
        Dk,
        [ins[i] for i in keep],
        outs,
        lin.state_labels,
        name or f"{lin.name}_closed",
    )


def select(
    lin: ct.StateSpace,
    inputs: Sequence[str],
    outputs: Sequence[str],
    *,
    reduce: bool = True,
    name: str | None = None,
    sign: float = 1.0,
) -> ct.StateSpace:
    """The sub-system from ``inputs`` to ``outputs``, without its disconnected states.

    With ``reduce`` (default), states that the inputs cannot reach, or that
    cannot reach the outputs, through the *structural* non-zeros of A, B and
    C are removed.  This is exact (no tolerance: the removed states are
    exactly uncontrollable or unobservable), and it is what keeps, e.g., the
    EKF's covariance out of every transfer function: at an equilibrium the
    innovation is zero, so the covariance does not feed the estimate.
    Pole-zero cancellations that are not structural (the PI zero on the
    actuator pole) are kept, so they can be seen.

    Parameters
    ----------
    lin : control.StateSpace
        A named linear system.
    inputs, outputs : sequence of str
        Signal names.
    reduce : bool
        Remove the structurally disconnected states.
    name : str, optional
        Name of the result.
    sign : {1.0, -1.0}
        -1 returns the negated sub-system (C and D negated, exactly), e.g. a loop
        transfer function L = -G, without a second system built.

    Returns
    -------
    control.StateSpace
        Named inputs, outputs and the kept states.
    """
    if sign not in (1.0, -1.0):
        raise ValueError(f"sign = {sign!r} must be 1 or -1")
    iu = _index(lin.input_labels, inputs, "input")
    iy = _index(lin.output_labels, outputs, "output")
    A, B, C, D = lin.A, lin.B[:, iu], lin.C[iy], lin.D[np.ix_(iy, iu)]
    keep = np.arange(A.shape[0])
    if reduce:
        keep = _connected(A != 0, np.any(B != 0, axis=1), np.any(C != 0, axis=0))
    return _named(
        A[np.ix_(keep, keep)],
        B[keep],
        sign * C[:, keep],
        sign * D,
        inputs,
        outputs,
        [lin.state_labels[i] for i in keep],
        name or f"{lin.name}_sub",
    )


def _connected(S: np.ndarray, driven: np.ndarray, seen: np.ndarray) -> np.ndarray:
    """Indices of the states that the inputs reach (from ``driven``) and that reach the
    outputs (to ``seen``) along S[i, j]: j drives i; kept per pattern (an envelope's
    operating points share one)."""
    return _connected_cached(S.shape[0], S.tobytes(), driven.tobytes(), seen.tobytes())


@lru_cache(maxsize=256)
def _connected_cached(n: int, S: bytes, driven: bytes, seen: bytes) -> np.ndarray:
    M = np.frombuffer(S, dtype=bool).reshape(n, n)
    reach = _closure(M, np.frombuffer(driven, dtype=bool).copy())
    observe = _closure(M.T, np.frombuffer(seen, dtype=bool).copy())
    keep = np.flatnonzero(reach & observe)
    keep.flags.writeable = False
    return keep


def _closure(S: np.ndarray, seed: np.ndarray) -> np.ndarray:
    """States reachable from ``seed`` along edges j -> i where S[i, j]."""
    W = S.astype(float)  # a matrix-vector product per sweep: S[:, mark].any(1) = W @ mark > 0
    mark = seed.copy()
    while True:
        new = mark | (W @ mark > 0.0)
        if (new == mark).all():
            return mark
        mark = new
