"""The soft wing: PCC dynamics with the lift torque, lift force output (Eq. state)."""

from __future__ import annotations

import control as ct
import numpy as np

from ..params import WingParams
from ..physics.dynamics import WingModel
from ._common import guard, resolve

__all__ = ["wing"]


def wing(params: WingParams | None = None, name: str = "wing") -> ct.NonlinearIOSystem:
    """The wing's curvature dynamics and lift (Eqs. wingdynamicsform, state, flexpanded).

    ``M theta'' + 1/2 M' theta'^2 + k theta + n k_a(P)(theta - theta_nat)
    + D theta' + tau_l(theta, alpha) = 0``, with the lift ``F_l(theta, alpha)``
    as output.

    Parameters
    ----------
    params : WingParams, optional
        Default: the paper's wing.
    name : str
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``P`` (Pa) and ``alpha`` (rad); states ``theta`` (rad) and
        ``theta_dot`` (rad/s); outputs ``theta`` (rad) and ``F_l`` (N).

    Examples
    --------
    >>> import wingctl
    >>> w = wingctl.wing()
    >>> w.input_labels, w.state_labels, w.output_labels
    (['P', 'alpha'], ['theta', 'theta_dot'], ['theta', 'F_l'])
    """
    p = resolve(params)
    model = WingModel(p)
    accel, lift = model.accel, model.lift
    check = guard(name)

    def updfcn(t, x, u, prm):
        check(prm)
        th, thd = float(x[0]), float(x[1])
        return np.array([thd, accel(th, thd, float(u[0]), float(u[1]))])

    def outfcn(t, x, u, prm):
        th = float(x[0])
        return np.array([th, lift(th, float(u[1]))])

    sys = ct.nlsys(
        updfcn,
        outfcn,
        inputs=["P", "alpha"],
        states=["theta", "theta_dot"],
        outputs=["theta", "F_l"],
        name=name,
    )
    return sys
