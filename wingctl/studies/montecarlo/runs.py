"""One Monte Carlo run: a plant that differs from the controller's model, one gust train.

:func:`uncertain_loop` builds the loop with :func:`wingctl.system.gust_loop`: the
plant's parts (actuator, wing, e-skin) from the sampled parameters, the
observer, lift inversion and controller from the nominal ones.
:func:`single_run` simulates one row through the public API; :func:`run_rows`
computes the same for many rows without rebuilding anything: the loop is
compiled once (:class:`wingctl.sim.Simulator`) and each row only changes the
plant blocks' parameter slices (``BlockModel.values_for``).  Both go through
the same steady state, integration and metrics, so they agree exactly
(tested).

A run starts from the plant's steady state at the gust's first sample, found by
Newton on the whole loop.  A loop of a plant and an EKF has more than one: the
observer's Riccati equation has an indefinite solution beside the stabilising
positive definite one, and Newton from the nominal steady state lands on it for
about 4 % of the sampled plants (88 of 2000, seed 0), which were then reported
unstable and run from a covariance no filter reaches.  So Newton starts from the
first-order prediction (:func:`wingctl.system.steady_state_sensitivity`), then
from the nominal steady state, then by continuation in the parameters, and the
first *stable* steady state found is the run's; where none is stable (a plant the
nominal controller cannot hold), the first found, reported unstable
(docs/paper-notes.md N22).

The metrics are this study's definitions on the loop's named signals: the
lift ``F_l`` against the reference, the estimate ``alpha_hat`` against the
true ``alpha``, and the time the command ``P_cmd`` sits at a limit.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ...blocks import actuator, eskin, lift_inversion, pi_controller, wing
from ...disturbances.gusts import PAPER_GUSTS
from ...errors import OperatingPointError, SimulationError
from ...observers import observer
from ...params import WingParams
from ...sim import Simulator
from ...system import (
    CLOSED_LOOP_OUTPUTS,
    gust_loop,
    loop_model,
    newton,
    steady_state_sensitivity,
    trim_state,
)
from ..metrics import rmse
from .spec import SENSOR_PARAMETERS, plant_parameters

#: The e-skin block's parameter behind each sensor column.
SENSOR_PARAMETERS_BLOCK = {"eskin_scale": "scale", "eskin_bias": "bias"}

__all__ = ["METRICS", "run_rows", "single_run", "uncertain_loop"]

#: Metric columns of a Monte Carlo DataFrame (units in :func:`single_run`).
METRICS = (
    "stable",
    "lift_rmse",
    "lift_peak_error",
    "alpha_hat_rmse",
    "alpha_hat_peak_error",
    "saturation_time",
)

#: The runs' tolerance (RODAS4, the compiled default).  Measured on 300 rows of seed 0
#: against runs at rtol 1e-9: the RMSEs within 1e-5 relative and the peak errors within
#: 2.5e-5 (CasADi's Rosenbrock at 1e-6 gave 1.9e-5, in more time); the
#: saturation time, a count of samples at a limit, differed by one sample (0.02 s) in one
#: row.  The statistics' own sampling error is about 1 %.
_RTOL = 1e-5

#: Roles of the blocks that belong to the real wing (they take the sampled parameters).
PLANT_ROLES = ("actuator", "plant", "sensor")


def uncertain_loop(plant: WingParams, model: WingParams | None = None):
    """The gust-rejection loop with the plant built from ``plant`` and the rest from ``model``.

    Parameters
    ----------
    plant : WingParams
        The real wing (actuator, wing and e-skin blocks).
    model : WingParams, optional
        What the observer, lift inversion and controller assume (default
        ``plant``: then this is :func:`wingctl.closed_loop`).

    Returns
    -------
    control.InterconnectedSystem
        Same blocks, signals and states as :func:`wingctl.closed_loop`.  Its
        steady state (:func:`wingctl.system.trim_state`) is the true one: the
        estimate is biased at rest when the two wings differ.
    """
    model = plant if model is None else model
    return gust_loop(
        model,
        plant=[actuator(plant), wing(plant)],
        sensor=eskin(plant),
        observer=observer(model),
        controller=[lift_inversion(model), pi_controller(model, dropout_fallback=True)],
        outputs=list(CLOSED_LOOP_OUTPUTS),
        name="uncertain_loop",
    )


def _gust(row, dt: float):
    family = PAPER_GUSTS.replace(
        amplitude=float(row["amplitude"]), duration=float(row["duration"])
    )
    t = family.time(dt)
    return t, family.alpha(t)


def _plant(row, params: WingParams) -> WingParams:
    return plant_parameters(
        {k: float(v) for k, v in row.items() if k not in ("amplitude", "duration")}, params
    )


def _sensor(row) -> dict[str, float]:
    """The run's e-skin (scale, bias) where the row sets them (a calibrated e-skin)."""
    return {SENSOR_PARAMETERS_BLOCK[k]: float(row[k]) for k in SENSOR_PARAMETERS if k in row}


def _metrics(t, F_ref, alpha, named: dict, model: WingParams, stable: bool) -> dict[str, float]:
    F_l, a_hat, P_cmd = named["F_l"], named["alpha_hat"], named["P_cmd"]
    dt = float(t[1] - t[0])
    at_limit = (P_cmd <= model.P_min) | (P_cmd >= model.P_max)
    return {
        "stable": stable,
        "lift_rmse": rmse(F_l, F_ref),
        "lift_peak_error": float(np.max(np.abs(F_l - F_ref))),
        "alpha_hat_rmse": rmse(a_hat, alpha),
        "alpha_hat_peak_error": float(np.max(np.abs(a_hat - alpha))),
        "saturation_time": float(np.sum(at_limit) * dt),
    }


class _Batch:
    """The nominal loop compiled once; one row at a time changes the plant's parameters."""

    def __init__(self, params: WingParams) -> None:
        self.params = params
        self.loop = uncertain_loop(params, params)
        self.lm = loop_model(self.loop)
        self.sim = Simulator(self.lm, rtol=_RTOL)
        self.plant_blocks = [
            n
            for n, bm in zip(self.lm.names, self.lm.blocks, strict=True)
            if bm.info.get("role") in PLANT_ROLES and bm.values_from is not None
        ]
        self.sensor = next(
            n
            for n, bm in zip(self.lm.names, self.lm.blocks, strict=True)
            if bm.info.get("role") == "sensor"
        )
        self.guess = trim_state(self.loop, [params.F_ref, 0.0, 0.0], model=self.lm)
        self._starts: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}

    def param_vector(self, plant: WingParams, sensor: dict | None = None) -> np.ndarray:
        p = self.lm.params_for({n: self.lm.block(n).values_for(plant) for n in self.plant_blocks})
        if sensor:  # the e-skin block's own parameters (scale, bias), by name
            a0 = self.lm.param_slices[self.lm.index(self.sensor)][0]
            for name, a, _ in self.lm.block(self.sensor).param_slices:
                if name in sensor:
                    p[a0 + a] = sensor[name]
        return p

    def _start(self, u0: tuple) -> tuple[np.ndarray, np.ndarray]:
        """The nominal steady state at the inputs u0 and its sensitivity to the
        parameters (kept per u0: every gust of the study starts at the same); a zero
        sensitivity where the nominal Jacobian is singular (the prediction is then the
        nominal steady state)."""
        if u0 not in self._starts:
            x = self.guess if u0[1] == 0.0 else trim_state(self.loop, u0, model=self.lm)
            u = np.asarray(u0, float)
            try:
                S = steady_state_sensitivity(self.lm, x, u, self.lm.p0)
            except OperatingPointError:
                S = np.zeros((x.size, self.lm.p0.size))
            self._starts[u0] = (x, S)
        return self._starts[u0]

    def steady_state(self, u0, p) -> tuple[np.ndarray, bool]:
        """The plant's steady state and whether it is stable (module notes): Newton from
        the first-order prediction, from the nominal steady state, then in steps from
        the nominal parameters; the first stable one found, else the first found."""
        x_nom, S = self._start(tuple(float(v) for v in u0))
        u = np.asarray(u0, float)
        lm = self.lm

        def continuation():
            x = x_nom
            for s in np.linspace(0.25, 1.0, 4):
                x = newton(lm, x, u, lm.p0 + s * (p - lm.p0))
            return x

        starts = (
            lambda: newton(lm, x_nom + S @ (p - lm.p0), u, p),
            lambda: newton(lm, x_nom, u, p),
            continuation,
        )
        first, error = None, None
        for start in starts:
            try:
                x = start()
            except OperatingPointError as exc:
                error = error or exc
                continue
            if self.stable(x, u0, p):
                return x, True
            first = x if first is None else first
        if first is None:
            raise error
        return first, False

    def stable(self, x, u0, p) -> bool:
        """Whether the steady state is asymptotically stable (every eigenvalue Re < 0)."""
        A = self.lm.numeric("fjac")(x, u0, np.ones(self.lm.m.numel()), p)[1]
        return bool(np.max(np.linalg.eigvals(A).real) < 0.0)

    def run(self, row, dt: float) -> dict:
        plant = _plant(row, self.params)
        p = self.param_vector(plant, _sensor(row))
        t, alpha = _gust(row, dt)
        F_ref = self.params.F_ref
        U = np.vstack([np.full(t.size, F_ref), alpha, np.zeros(t.size)])
        M = np.ones((self.lm.m.numel(), t.size))
        u0 = [F_ref, float(alpha[0]), 0.0]
        x0, stable = self.steady_state(u0, p)
        run = self.sim.integrate(t, U, M, x0, params=p, name=self.loop.name)
        named = dict(zip(self.loop.output_labels, run.outputs, strict=True))
        return _metrics(t, F_ref, alpha, named, self.params, stable)


@lru_cache(maxsize=4)
def _batch(params: WingParams) -> _Batch:
    """The compiled batch of a nominal wing, built once per process (a memo of a pure
    construction: Monte Carlo workers reuse it across chunks)."""
    return _Batch(params)


def single_run(row, params: WingParams | None = None, dt: float = 0.02) -> dict[str, float]:
    """Metrics of one run (the reference for :func:`run_rows`).

    Parameters
    ----------
    row : mapping
        ``amplitude`` (rad), ``duration`` (s) and plant parameters by name
        (a row of :func:`wingctl.studies.montecarlo.sample`).
    params : WingParams, optional
        The nominal wing (the controller's model).
    dt : float
        Sample time, s.

    Returns
    -------
    dict
        ``stable`` (the steady state before the gust is asymptotically
        stable), ``lift_rmse``, ``lift_peak_error`` (N, lift minus F_ref),
        ``alpha_hat_rmse``, ``alpha_hat_peak_error`` (rad, estimate minus
        the true alpha) and ``saturation_time`` (s with the pressure command
        at a limit).

    Raises
    ------
    OperatingPointError, SimulationError
        A plant the nominal controller cannot hold at rest, or a failed run.
    """
    model = WingParams() if params is None else params
    return _batch(model).run(row, dt)


def run_rows(rows: list[dict], params: WingParams, dt: float = 0.02) -> list[dict]:
    """:func:`single_run` for many rows, sharing one compiled loop.

    A row whose loop has no steady state or whose run fails gets NaN metrics and
    the reason in ``error`` (empty otherwise), where :func:`single_run` raises.
    """
    batch = _batch(params)
    out = []
    for row in rows:
        try:
            metrics = batch.run(row, dt)
        except (OperatingPointError, SimulationError) as exc:
            out.append({**dict.fromkeys(METRICS, math.nan), "stable": False, "error": str(exc)})
            continue
        out.append({**metrics, "error": ""})
    return out
