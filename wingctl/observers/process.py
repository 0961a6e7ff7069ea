"""What an observer believes: a plant block, the roles of its signals, its default tuning.

:class:`ProcessModel` names a plant block and which of its inputs the observer
knows, which it estimates and which output it measures.  :func:`wing_process`
is the wing's: the paper's (Eq. extendedstate, the quasi-steady wing) by
default, whatever the real wing's ``hydro`` is: the paper's observer is
designed on the quasi-steady model; ``hydro="unsteady"`` gives the observer
the wing in water, its four lag states augmented (docs/paper-notes.md H10).

:func:`default_tuning` extends the paper's Q and P0 to the lag states.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..blocks.base import BlockModel
from ..errors import ParameterError
from ..params import WingParams
from .covariance import DEFAULT_P0

__all__ = [
    "HYDRO_CHOICES",
    "LAG_RELATIVE_ERROR",
    "ProcessModel",
    "default_tuning",
    "extended_equations",
    "wing_process",
]

#: The hydrodynamic models an observer may believe.
HYDRO_CHOICES = ("quasi-steady", "unsteady")

#: Relative error of the lag model assumed by the default Q of the lag states: the
#: spread of each lag state's own error, as a fraction of the size of its input
#: (docs/paper-notes.md H10).
LAG_RELATIVE_ERROR = 0.2


@dataclass(frozen=True)
class ProcessModel:
    """What the observer believes: a plant block and the roles of its signals.

    Attributes
    ----------
    plant : BlockModel
        The plant's definition (e.g. :func:`wingctl.blocks.wing.wing_model`).
    known : tuple of str
        Plant inputs the observer receives as its own inputs, by the same names.
    disturbances : tuple of str
        Plant inputs estimated as states (``<name>_hat``).
    measured : str
        The plant output the sensor reads; the observer's input is ``<name>_meas``.
    leak : tuple of float
        Time constant tau_d (s) of each disturbance's model d' = -d / tau_d;
        ``inf`` (default) is the paper's random walk d' = 0.
    """

    plant: BlockModel
    known: tuple[str, ...]
    disturbances: tuple[str, ...]
    measured: str
    leak: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        ins, outs = self.plant.input_names, self.plant.output_names
        if sorted(self.known + self.disturbances) != sorted(ins):
            raise ValueError(
                f"known {self.known} and disturbances {self.disturbances} must split the "
                f"plant's inputs {ins}"
            )
        if self.measured not in outs:
            raise ValueError(f"measured output {self.measured!r} is not among {outs}")
        leak = self.leak or (math.inf,) * len(self.disturbances)
        if len(leak) != len(self.disturbances) or any(not (t > 0) for t in leak):
            raise ValueError(f"leak {self.leak} must give one time constant > 0 s per disturbance")
        object.__setattr__(self, "leak", tuple(float(t) for t in leak))

    @property
    def size(self) -> int:
        """Number of estimated states (plant states plus disturbances)."""
        return len(self.plant.states) + len(self.disturbances)

    @property
    def estimates(self) -> list[str]:
        """Names of the estimated states: ``<plant state>_hat``, then ``<disturbance>_hat``."""
        return [f"{s.name}_hat" for s in self.plant.states] + [
            f"{d}_hat" for d in self.disturbances
        ]


def _hydro(hydro: str) -> str:
    if hydro not in HYDRO_CHOICES:
        raise ParameterError(
            f"observer hydro = {hydro!r} is not a hydrodynamic model; valid: "
            f"{', '.join(map(repr, HYDRO_CHOICES))}"
        )
    return hydro


def wing_process(
    params: WingParams, leak: float | None = None, hydro: str = "quasi-steady"
) -> ProcessModel:
    """The wing's process model: P known, alpha estimated, theta measured.

    Parameters
    ----------
    params : WingParams
        The wing the observer believes in (its ``hydro`` field is not used).
    leak : float, optional
        Time constant T_alpha of alpha's model alpha' = -alpha / T_alpha, s (inf:
        the paper's random walk); default ``params.T_alpha``.
    hydro : {"quasi-steady", "unsteady"}
        The hydrodynamics the observer believes: the paper's quasi-steady wing
        (Eq. extendedstate; default) or the wing in water with its lag states.

    Returns
    -------
    ProcessModel
        Extended state [theta, theta_dot, alpha] (quasi-steady) or [theta,
        theta_dot, lag_W1, lag_W2, lag_G1, lag_G2, alpha] (unsteady).
    """
    from ..blocks.wing import wing_model

    believed = params.replace(hydro=_hydro(hydro))
    leak = params.T_alpha if leak is None else leak
    return ProcessModel(wing_model(believed), ("P",), ("alpha",), "theta", (leak,))


def default_tuning(model: ProcessModel, params: WingParams) -> tuple[np.ndarray, np.ndarray]:
    """The default (Q, P0) of a wing process model.

    For the paper's three states: ``params.Q`` and
    :data:`~wingctl.observers.covariance.DEFAULT_P0`.  For the unsteady wing the
    paper's entries keep their places (theta, theta_dot, alpha) and each lag
    state x_i (rad, rate lambda_i) gets, independently:

    - process noise ``q_i = 2 lambda_i (eps s)^2`` (rad^2/s), the intensity
      whose stationary spread on ``x_i' = -lambda_i x_i + w`` is ``eps s``:
      the lag model is trusted to ``eps = LAG_RELATIVE_ERROR`` of the typical
      size s of its input (e_W: F_theta/F_alpha times 0.5 rad of theta; e_G: the
      0.2 rad of the paper's gusts);
    - initial variance equal to its input's (a lag state at rest is a copy
      of its input): (F_theta/F_alpha)^2 P0_theta for e_W, P0_alpha for e_G.

    Parameters
    ----------
    model : ProcessModel
        From :func:`wing_process`.
    params : WingParams
        Its ``Q_diag`` and lift fit.

    Returns
    -------
    (ndarray, ndarray)
        Q (rad^2/s per state, theta_dot rad^2/s^3) and P0, n x n diagonal.
    """
    from ..model.hydro.unsteady import LAG_STATES, unsteady_constants

    names = [s.name for s in model.plant.states]
    if names == ["theta", "theta_dot"]:
        return params.Q, DEFAULT_P0
    if names != ["theta", "theta_dot", *LAG_STATES]:
        raise ValueError(
            f"no default tuning for a process with states {names}; pass Q and P0 explicitly"
        )
    c = unsteady_constants(params)
    ratio = params.F_theta / params.F_alpha
    q_th, q_thd, q_a = params.Q_diag
    p_th, p_thd, p_a = np.diag(DEFAULT_P0)
    eps = LAG_RELATIVE_ERROR
    s_W, s_G = ratio * 0.5, 0.2
    q_lag = [2.0 * lam * (eps * s_W) ** 2 for lam in c["W_rate"]]
    q_lag += [2.0 * lam * (eps * s_G) ** 2 for lam in c["G_rate"]]
    p_lag = [ratio**2 * p_th] * 2 + [p_a] * 2
    Q = np.diag([q_th, q_thd, *q_lag, q_a])
    P0 = np.diag([p_th, p_thd, *p_lag, p_a])
    return Q, P0


def extended_equations(model: ProcessModel, z, u_known, p_plant, rates):
    """(f, h) of the extended model: the plant block's expressions with the disturbances
    as states, ``d' = -rate d``.

    Parameters
    ----------
    model : ProcessModel
        The process model.
    z : casadi SX or MX
        The extended state [plant states, disturbances].
    u_known : sequence
        The known inputs, in ``model.known`` order (symbols or numbers).
    p_plant : casadi SX, MX or DM
        The plant block's parameter vector.
    rates : sequence
        The leak rate of each disturbance, 1/s (symbols or numbers; 0 for the paper's
        random walk); a block parameter, so a new leak needs no rebuild.

    Returns
    -------
    (f, h)
        The extended state derivative and the measured output, as expressions.
    """
    pl = model.plant
    n_p = len(pl.states)
    u = [
        u_known[model.known.index(n)] if n in model.known else z[n_p + model.disturbances.index(n)]
        for n in pl.input_names
    ]
    dx, y = pl.functions()(z[:n_p], ca.vertcat(*u), ca.DM.ones(pl.m.numel()), p_plant)
    f = ca.vertcat(dx, *[-rates[i] * z[n_p + i] for i in range(len(model.disturbances))])
    return f, y[pl.output_names.index(model.measured)]
