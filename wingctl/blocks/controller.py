"""The curvature PI controller with pressure saturation and anti-windup (Sec. III-B).

E-skin dropouts: a dropped sample is a NaN ``theta_meas``.  Fed to a PI law
it would make the command NaN.  With ``dropout_fallback=True`` (what
:func:`wingctl.closed_loop` builds) the controller has a third input,
``theta_hat``, the observer's curvature estimate, and uses it in place of
the measurement for as long as the measurement is NaN.  During a gap the
observer predicts the curvature from the pressure it knows and its last
alpha_hat, so the loop keeps acting on a model-based curvature instead of
freezing; when the measurement returns the PI switches back.  The switch
itself moves the command by kp times the curvature estimation error (690 Pa
in the 0.5 s dropout test); the re-converging alpha_hat then moves
theta_ref, by 10 kPa within one 0.01 s sample there: the catch-up on the
alpha change the gap missed, which the 1 s actuator smooths.
Holding the command instead would need a memory state and leaves the
integrator acting on a stale error; zeroing the error drops the
proportional action abruptly, a jump of kp e (22 kPa mid-gust in the
dropout test; docs/paper-notes.md, N18).
"""

from __future__ import annotations

import math
import numbers

import control as ct
import numpy as np

from ..errors import ParameterError
from ..params import WingParams
from ._common import Kernel, make_block, resolve

__all__ = ["PIKernel", "pi_controller"]


class PIKernel(Kernel):
    """PI law with saturation and back-calculation, in plain numpy.

    State ``P_i`` is the integral action in Pa.  With ``e = theta_ref -
    theta_meas`` and the unsaturated command ``v = kp e + P_i``::

        P_cmd  = clip(v, P_min, P_max)
        P_i'   = ki e + kt (P_cmd - v)

    ``u = [theta_ref, theta_meas]``, or ``[theta_ref, theta_meas, theta_hat]``
    with ``fallback``: then a NaN ``theta_meas`` (a dropout) is replaced by
    ``theta_hat`` in ``e``.

    While the command is inside the limits the second term is zero (plain
    PI).  At a limit it bleeds the integrator back at rate kt (1/s) so it
    tracks the limit instead of winding up.  This back-calculation scheme is
    continuous in the state, which implicit (BDF/LSODA) solvers need. The
    alternative, conditional integration (clamping), switches the integrator
    on and off at the limit, and that discontinuity makes implicit solvers
    chatter along it with tiny steps.
    """

    nstates = 1
    feedthrough = True

    def __init__(
        self, kp: float, ki: float, kt: float, P_min: float, P_max: float, fallback: bool = False
    ) -> None:
        self.kp, self.ki, self.kt = kp, ki, kt
        self.P_min, self.P_max = P_min, P_max
        self.fallback = fallback

    def feedback(self, u) -> float:
        """The curvature fed back, rad: ``theta_meas``, or ``theta_hat`` while it is NaN."""
        y = u[1]
        if y != y and self.fallback:
            return u[2]
        return y

    def command(self, P_i: float, theta_ref: float, theta_meas: float) -> tuple[float, float]:
        """(P_cmd, unsaturated v), Pa."""
        v = self.kp * (theta_ref - theta_meas) + P_i
        return min(max(v, self.P_min), self.P_max), v

    def f(self, x, u):
        """[dP_i/dt] in Pa/s, for x = [P_i], u = [theta_ref, theta_meas(, theta_hat)]."""
        y = self.feedback(u)
        P_cmd, v = self.command(x[0], u[0], y)
        return [self.ki * (u[0] - y) + self.kt * (P_cmd - v)]

    def g(self, x, u):
        return [self.command(x[0], u[0], self.feedback(u))[0]]

    def steady_integral(self, P_cmd: float, theta_ref: float, theta_meas: float) -> float:
        """The integral state that is at rest with these signals and this command, Pa.

        Inside the limits ``P_i = P_cmd - kp e`` with ``e = 0``; at a limit,
        ``ki e + kt (P_cmd - v) = 0`` gives ``v = P_cmd + ki e / kt``.
        """
        e = theta_ref - theta_meas
        if self.P_min < P_cmd < self.P_max or self.kt == 0.0:
            return P_cmd - self.kp * e
        return P_cmd + (self.ki / self.kt - self.kp) * e

    def jacobian(self, x, u):
        """(A, B, C, D) at (x, u); on a saturation limit the saturated branch is taken.

        With the dropout fallback the error reads ``theta_hat`` (third input)
        while ``theta_meas`` is NaN, and ``theta_meas`` otherwise.
        """
        _P_cmd, v = self.command(x[0], u[0], self.feedback(u))
        s = 1.0 if self.P_min < v < self.P_max else 0.0  # dP_cmd/dv
        if not self.fallback:
            de = np.array([[1.0, -1.0]])
        elif u[1] != u[1]:  # dropout: the estimate is fed back
            de = np.array([[1.0, 0.0, -1.0]])
        else:
            de = np.array([[1.0, -1.0, 0.0]])
        A = np.array([[self.kt * (s - 1.0)]])
        B = (self.ki + self.kt * (s - 1.0) * self.kp) * de
        return A, B, np.array([[s]]), s * self.kp * de


def pi_controller(
    params: WingParams | None = None,
    kp: float | None = None,
    ki: float | None = None,
    P_min: float | None = None,
    P_max: float | None = None,
    kt: float | None = None,
    name: str = "controller",
    dropout_fallback: bool = False,
) -> ct.NonlinearIOSystem:
    """PI controller steering the measured curvature to the reference by commanding pressure.

    Parameters
    ----------
    params : WingParams, optional
        Source of the defaults (the paper's: kp = ki = 5e5, limits 0-80 kPa).
    kp : float, optional
        Proportional gain, Pa/rad, >= 0.
    ki : float, optional
        Integral gain, Pa/(rad s), >= 0.
    P_min, P_max : float, optional
        Command saturation, Pa, ``P_min < P_max``.
    kt : float, optional
        Anti-windup tracking gain, 1/s, >= 0 (0 disables anti-windup).
    name : str
        System name.
    dropout_fallback : bool
        Add a third input ``theta_hat`` (rad, the observer's estimate) used in
        place of ``theta_meas`` while the measurement is NaN (an e-skin
        dropout).  :func:`wingctl.closed_loop` builds the controller this way.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``theta_ref`` (rad), ``theta_meas`` (rad) and, with
        ``dropout_fallback``, ``theta_hat`` (rad); state ``P_i`` (Pa, the
        integral action); output ``P_cmd`` (Pa), always within
        ``[P_min, P_max]``.  See :class:`PIKernel` for the saturation and
        back-calculation scheme.

    Raises
    ------
    ParameterError
        A gain that is not a finite number >= 0, a limit that is not finite,
        or ``P_min >= P_max``.

    Notes
    -----
    With ``kp / ki = tau_p`` (the paper's gains and 1 s actuator), the PI zero
    at -ki/kp cancels the actuator pole at -1/tau_p.

    Examples
    --------
    >>> import wingctl
    >>> c = wingctl.pi_controller()
    >>> c.input_labels, c.state_labels, c.output_labels
    (['theta_ref', 'theta_meas'], ['P_i'], ['P_cmd'])
    """
    p = resolve(params)
    kp = p.kp if kp is None else kp
    ki = p.ki if ki is None else ki
    kt = p.kt if kt is None else kt
    P_min = p.P_min if P_min is None else P_min
    P_max = p.P_max if P_max is None else P_max
    units = {"kp": "Pa/rad", "ki": "Pa/(rad s)", "kt": "1/s"}
    for label, v in (("kp", kp), ("ki", ki), ("kt", kt)):
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v) or v < 0:
            raise ParameterError(
                f"{label} = {v!r} {units[label]} must be a finite number in [0, inf)"
            )
    for label, v in (("P_min", P_min), ("P_max", P_max)):
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
            raise ParameterError(f"{label} = {v!r} Pa must be a finite number")
    if not P_min < P_max:
        raise ParameterError(f"P_min = {P_min!r} Pa must be below P_max = {P_max!r} Pa")
    kernel = PIKernel(
        float(kp), float(ki), float(kt), float(P_min), float(P_max), bool(dropout_fallback)
    )
    inputs = ["theta_ref", "theta_meas"] + (["theta_hat"] if dropout_fallback else [])
    return make_block(kernel, inputs=inputs, states=["P_i"], outputs=["P_cmd"], name=name)
