"""The paper's loops (Fig. 6), each made by :func:`wingctl.system.gust_loop`."""

from __future__ import annotations

import control as ct

from ..blocks import actuator, lift_inversion, pi_controller, pressure_hold, wing
from ..blocks.base import resolve
from ..params import WingParams
from .builder import gust_loop

__all__ = [
    "CLOSED_LOOP_INPUTS",
    "CLOSED_LOOP_OUTPUTS",
    "closed_loop",
    "constant_pressure_loop",
    "observer_test_loop",
    "open_loop",
]

#: Inputs and outputs of :func:`closed_loop` (and of loops built like it).
CLOSED_LOOP_INPUTS = ("F_ref", "alpha", "theta_noise")
CLOSED_LOOP_OUTPUTS = (
    "theta",
    "F_l",
    "alpha_hat",
    "theta_ref",
    "P",
    "P_cmd",
    "theta_hat",
    "theta_dot_hat",
    "theta_meas",
)
_UNCONTROLLED_OUTPUTS = (
    "theta",
    "F_l",
    "alpha_hat",
    "P",
    "P_cmd",
    "theta_hat",
    "theta_dot_hat",
    "theta_meas",
)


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
        Inputs ``P_cmd`` (Pa), ``alpha`` (rad); outputs ``theta`` (rad), ``F_l`` (N),
        ``P`` (Pa); states ``actuator_P``, ``wing_theta``, ``wing_theta_dot``.

    Examples
    --------
    >>> import wingctl
    >>> sys = wingctl.open_loop()
    >>> sys.input_labels, sys.output_labels
    (['P_cmd', 'alpha'], ['theta', 'F_l', 'P'])
    """
    p = resolve(params)
    return ct.interconnect(
        [actuator(p), wing(p)], inputs=["P_cmd", "alpha"], outputs=["theta", "F_l", "P"], name=name
    )


def observer_test_loop(
    params: WingParams | None = None,
    Q=None,
    R: float | None = None,
    P0=None,
    name: str = "observer_test",
    *,
    observer="default",
) -> ct.InterconnectedSystem:
    """The paper's EKF test: pressure commanded in open loop, the observer running.

    Parameters
    ----------
    params : WingParams, optional
        Default: the paper's wing.
    Q, R, P0 : optional
        Observer tuning, see :func:`wingctl.observer`.
    name : str
        System name.
    observer : str or Block
        ``"default"`` (the paper's observer, on the quasi-steady wing), ``"unsteady"``
        (the observer given the wing in water) or a Block; see
        :func:`wingctl.system.gust_loop`.

    Returns
    -------
    control.InterconnectedSystem
        Blocks actuator, wing, eskin, observer.  Inputs ``P_cmd`` (Pa), ``alpha``
        (rad), ``theta_noise`` (rad); outputs ``theta``, ``F_l``, ``alpha_hat``, ``P``,
        ``theta_hat``, ``theta_dot_hat``, ``theta_meas``.
    """
    return gust_loop(
        params,
        controller=None,
        observer=observer,
        Q=Q,
        R=R,
        P0=P0,
        outputs=["theta", "F_l", "alpha_hat", "P", "theta_hat", "theta_dot_hat", "theta_meas"],
        name=name,
    )


def constant_pressure_loop(
    params: WingParams | None = None,
    P: float | None = None,
    Q=None,
    R: float | None = None,
    P0=None,
    name: str = "constant_pressure",
    *,
    observer="default",
) -> ct.InterconnectedSystem:
    """The paper's uncontrolled wing: pressure held, the observer still running.

    Parameters
    ----------
    params : WingParams, optional
        Default: the paper's wing.
    P : float, optional
        Held pressure, Pa; default ``params.P_hold`` (53582 Pa).
    Q, R, P0 : optional
        Observer tuning, see :func:`wingctl.observer`.
    name : str
        System name.
    observer : str or Block
        ``"default"`` (the paper's observer, on the quasi-steady wing), ``"unsteady"``
        (the observer given the wing in water) or a Block; see
        :func:`wingctl.system.gust_loop`.

    Returns
    -------
    control.InterconnectedSystem
        Blocks hold, actuator, wing, eskin, observer.  Inputs ``alpha`` (rad),
        ``theta_noise`` (rad); outputs ``theta``, ``F_l``, ``alpha_hat``, ``P``,
        ``P_cmd``, ``theta_hat``, ``theta_dot_hat``, ``theta_meas``.
    """
    p = resolve(params)
    held = pressure_hold(p.P_hold if P is None else P, p)
    return gust_loop(
        p,
        controller=held,
        observer=observer,
        Q=Q,
        R=R,
        P0=P0,
        outputs=list(_UNCONTROLLED_OUTPUTS),
        name=name,
    )


def closed_loop(
    params: WingParams | None = None,
    *,
    Q=None,
    R: float | None = None,
    P0=None,
    kp: float | None = None,
    ki: float | None = None,
    kt: float | None = None,
    P_min: float | None = None,
    P_max: float | None = None,
    observer="default",
    sensor=None,
    name: str = "closed_loop",
) -> ct.InterconnectedSystem:
    """The paper's gust-rejection loop (Fig. 6): observer, lift inversion and PI.

    Parameters
    ----------
    params : WingParams, optional
        Default: the paper's wing, gains and limits.
    Q, R, P0 : optional
        Observer tuning, see :func:`wingctl.observer`.
    kp, ki, kt, P_min, P_max : float, optional
        Controller gains and limits overriding ``params`` (see
        :func:`wingctl.pi_controller`).
    observer : str or Block
        ``"default"`` (the paper's observer, on the quasi-steady wing), ``"unsteady"``
        (the observer given the wing in water) or a Block; see
        :func:`wingctl.system.gust_loop`.
    sensor : Block, optional
        The curvature sensor; default the ideal ``eskin(params)`` (e.g.
        ``eskin(params, scale=0.9)`` for a miscalibrated one).
    name : str
        System name.

    Returns
    -------
    control.InterconnectedSystem
        Blocks actuator, wing, eskin, observer, reference, controller.  Inputs
        ``F_ref`` (N), ``alpha`` (rad), ``theta_noise`` (rad); outputs ``theta``
        (rad), ``F_l`` (N), ``alpha_hat`` (rad), ``theta_ref`` (rad), ``P`` (Pa),
        ``P_cmd`` (Pa), then ``theta_hat`` (rad), ``theta_dot_hat`` (rad/s) and
        ``theta_meas`` (rad).

    Examples
    --------
    >>> import numpy as np, wingctl
    >>> loop = wingctl.closed_loop()
    >>> [s.name for s in loop.syslist]
    ['actuator', 'wing', 'eskin', 'observer', 'reference', 'controller']
    >>> t = np.linspace(0.0, 10.0, 201)
    >>> r = wingctl.simulate(loop, t, {"F_ref": 0.2, "alpha": np.where(t < 1, 0.0, 0.05)},
    ...                      initial_state="trim")
    >>> round(float(r.outputs[1, -1]), 4)          # the lift is held at 0.2 N
    0.2
    """
    overrides = {
        k: v
        for k, v in dict(kp=kp, ki=ki, kt=kt, P_min=P_min, P_max=P_max).items()
        if v is not None
    }
    p = resolve(params)
    if overrides:
        p = resolve(p.replace(**overrides))
    return gust_loop(
        p,
        controller=[lift_inversion(p), pi_controller(p, dropout_fallback=True)],
        observer=observer,
        sensor=sensor,
        Q=Q,
        R=R,
        P0=P0,
        outputs=list(CLOSED_LOOP_OUTPUTS),
        name=name,
    )
