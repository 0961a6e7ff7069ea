"""The hydraulic pressure actuator (Eq. pressure)."""

from __future__ import annotations

import control as ct
import numpy as np

from ..params import WingParams
from ._common import guard, resolve

__all__ = ["actuator"]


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
    tau_p = p.tau_p
    check = guard(name)

    def updfcn(t, x, u, prm):
        check(prm)
        return np.array([(u[0] - x[0]) / tau_p])

    def outfcn(t, x, u, prm):
        return np.array([x[0]])

    return ct.nlsys(updfcn, outfcn, inputs=["P_cmd"], states=["P"], outputs=["P"], name=name)
