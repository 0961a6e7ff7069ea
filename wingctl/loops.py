"""Loops of the paper's block diagram, each a ``ct.interconnect`` of named blocks.

Every loop carries a ``trim_state(u0)`` method: the steady state for a
dictionary of constant inputs, used by ``simulate(..., initial_state="trim")``.
"""

from __future__ import annotations

import control as ct
import numpy as np

from .blocks import actuator, wing
from .blocks._common import resolve
from .params import WingParams
from .physics.statics import equilibrium_theta

__all__ = ["open_loop"]


def open_loop(
    params: WingParams | None = None, name: str = "open_loop"
) -> ct.InterconnectedSystem:
    """Actuator and wing in series: the plant the controller drives.

    Parameters
    ----------
    params : WingParams, optional
        Default: the paper's wing.
    name : str
        System name.

    Returns
    -------
    control.InterconnectedSystem
        Inputs ``P_cmd`` (Pa), ``alpha`` (rad); outputs ``theta`` (rad),
        ``F_l`` (N), ``P`` (Pa); states ``actuator_P``, ``wing_theta``,
        ``wing_theta_dot``.

    Examples
    --------
    >>> import wingctl
    >>> sys = wingctl.open_loop()
    >>> sys.input_labels, sys.output_labels
    (['P_cmd', 'alpha'], ['theta', 'F_l', 'P'])
    """
    p = resolve(params)
    sys = ct.interconnect(
        [actuator(p), wing(p)], inputs=["P_cmd", "alpha"], outputs=["theta", "F_l", "P"], name=name
    )

    def trim_state(u0: dict[str, float]) -> np.ndarray:
        P = u0["P_cmd"]
        return np.array([P, float(equilibrium_theta(P, u0["alpha"], p)), 0.0])

    sys.trim_state = trim_state
    sys.wing_params = p
    return sys
