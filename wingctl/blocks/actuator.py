"""The hydraulic pressure actuator (Eq. pressure)."""

from __future__ import annotations

import control as ct
import numpy as np

from ..params import WingParams
from ._common import Kernel, make_block, resolve

__all__ = ["ActuatorKernel", "actuator"]


class ActuatorKernel(Kernel):
    """``dP/dt = (P_cmd - P)/tau_p``; output P."""

    nstates = 1
    feedthrough = False

    def __init__(self, tau_p: float) -> None:
        self.tau_p = tau_p

    def f(self, x, u):
        return [(u[0] - x[0]) / self.tau_p]

    def g(self, x, u):
        return [x[0]]

    def jacobian(self, x, u):
        """(A, B, C, D): partial derivatives of f and g at (x, u)."""
        r = 1.0 / self.tau_p
        return np.array([[-r]]), np.array([[r]]), np.array([[1.0]]), np.zeros((1, 1))


def actuator(params: WingParams | None = None, name: str = "actuator") -> ct.NonlinearIOSystem:
    """First-order pressure actuator, ``dP/dt = (P_cmd - P) / tau_p``.

    The printed Eq. (pressure) reads ``-(P + P_c)/tau_p``, which drives P to
    -P_c; the text ("pressure will change from 0 to 99 % of P_c in 5 tau_p")
    fixes the sign used here.  The actuator is linear: pressure limits are
    enforced by the controller's saturation (:func:`wingctl.pi_controller`).

    Parameters
    ----------
    params : WingParams, optional
        Uses ``tau_p`` (s).  Default: the paper's wing.
    name : str
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Input ``P_cmd`` (Pa), state and output ``P`` (Pa).

    Examples
    --------
    >>> import wingctl
    >>> act = wingctl.actuator()
    >>> act.input_labels, act.output_labels
    (['P_cmd'], ['P'])
    """
    p = resolve(params)
    return make_block(
        ActuatorKernel(p.tau_p), inputs=["P_cmd"], states=["P"], outputs=["P"], name=name
    )
