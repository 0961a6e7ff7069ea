"""One design of the fixed structure: its hard constraints and its gust-lift objective.

**Constraints** (``DesignSpec``: ``disk_margin_min``, ``delay_margin_min_s``,
``eskin_scale_min``/``max``, ``sample_rate_hz``, ``latency_s``).  At each
envelope point (the lift reference, alpha at both ends of its full-rejection
range, :func:`wingctl.model.statics.full_rejection_range`, moved
:data:`END_FRACTION` of its width inside so that the trim is not at a
pressure limit, and alpha = 0) and each e-skin scale g in {min, 1, max}, the
loop *with that e-skin* is trimmed at its own (biased) steady state,
linearised and broken at every break (``P_cmd``, ``theta_meas``,
``P_meas``; :func:`wingctl.analysis.break_sweep.margins_at`):

- the steady state exists, unsaturated, and is stable;
- balanced disk margin >= ``disk_margin_min`` at every break;
- delay margin >= ``latency_s + 1/(2 f_s) + delay_margin_min_s`` at every
  break: the standard sampled-data approximation, a zero-order hold lags
  like half a sample period of delay (Franklin, Powell and Workman, *Digital
  Control of Dynamic Systems*, Sec. 6.2), the latency adds its own;
- at g = 1 the e-skin's small-signal gain range contains [g_min, g_max].

A miscalibrated loop whose end point saturates (the lift out of its reach
there) is skipped at that point, not failed: saturation is authority, not
stability; alpha = 0 must always trim.  Each constraint is a *slack*,
value/bound - 1 (>= 0 passes), so one number ranks them; the most negative
is the binding one.

**Objective**: the lift RMSE with control divided by the RMSE at constant
pressure, pooled over the gust set (the paper's gusts,
:data:`wingctl.disturbances.gusts.PAPER_GUSTS`, on the 0.01 s grid of
:func:`wingctl.studies.scenarios.gust_study`, or ``alpha`` CSV files).  The
closed loop is compiled once (:class:`wingctl.sim.Simulator`); a design only
changes the controller's and the observer's parameter slices (kp, ki, Q,
leak rate), so no graph is rebuilt.  The constant-pressure RMSEs do not
depend on the design and are computed once.

The approximation above is the search's screen; the search verifies its best designs on
the sampled loop itself (:func:`.constraints.sampled_constraints`; docs/paper-notes.md T1).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..analysis import Analyser
from ..blocks.eskin import eskin
from ..disturbances.gusts import PAPER_GUSTS
from ..errors import OperatingPointError, SimulationError, UnreachableLiftError, WingctlWarning
from ..observers.covariance import covariance_to_states
from ..params import WingParams
from ..params.spec import DesignSpec
from ..sim import Simulator, simulate
from ..system import closed_loop, constant_pressure_loop, loop_model, trim_state
from .constraints import END_FRACTION, envelope_alphas, eskin_gain, margin_constraints
from .space import DesignSpace

__all__ = [
    "END_FRACTION",
    "Evaluation",
    "Evaluator",
    "Setting",
    "envelope_alphas",
    "eskin_gain",
    "evaluator",
    "loop_parameters",
    "margin_constraints",
]

#: Grid of the paper's gusts, s (that of ``gust_study``, whose ratio is 0.665).
GUST_DT = 0.01


@dataclass(frozen=True)
class Setting:
    """Everything an evaluation depends on (hashable: one evaluator per setting).

    Attributes
    ----------
    params : WingParams
        The base configuration (the wing; its knobs are the start).
    spec : DesignSpec
        The requirements.
    space : DesignSpace
        The free knobs.
    alpha_files : tuple of str
        ``t,alpha`` CSV files of the gust set; empty: the paper's gusts.
    """

    params: WingParams = field(default_factory=WingParams)
    spec: DesignSpec = field(default_factory=DesignSpec)
    space: DesignSpace = field(default_factory=DesignSpace)
    alpha_files: tuple[str, ...] = ()


@dataclass(frozen=True)
class Evaluation:
    """The verdict on one design.

    Attributes
    ----------
    values : dict of str to float
        The knobs (SI units).
    rmse_ratio : float
        Pooled lift RMSE with control / at constant pressure (inf if a run failed).
    slacks : dict of str to float
        Every constraint's slack value/bound - 1, by a name saying what, where
        and at which scale (``disk@theta_meas a=+0.106 g=0.9``).
    details : dict of str to (float, float)
        (value, bound) of each constraint, in its unit.
    eskin_disk : float
        Smallest disk margin at the e-skin break over points and scales.
    steady_lift_error_N : float
        Largest |F_l - F_ref| of the steady states over the envelope, N (a leak
        biases alpha_hat; not constrained, reported).
    """

    values: dict[str, float]
    rmse_ratio: float
    slacks: dict[str, float]
    details: dict[str, tuple[float, float]]
    eskin_disk: float
    steady_lift_error_N: float

    @property
    def margin(self) -> float:
        """The smallest slack (>= 0: every constraint met)."""
        return min(self.slacks.values()) if self.slacks else -math.inf

    @property
    def feasible(self) -> bool:
        """Every constraint met and the objective finite."""
        return self.margin >= 0.0 and math.isfinite(self.rmse_ratio)

    @property
    def binding(self) -> str:
        """The constraint with the smallest slack."""
        return min(self.slacks, key=self.slacks.get)

    @property
    def relaxed_margin(self) -> float:
        """The smallest slack of every constraint but the disk margins."""
        v = [s for k, s in self.slacks.items() if not k.startswith(("disk@", "sampled disk@"))]
        return min(v) if v else -math.inf

    @property
    def relaxed_feasible(self) -> bool:
        """Every constraint but the disk margins met (the Pareto front's candidates)."""
        return self.relaxed_margin >= 0.0 and math.isfinite(self.rmse_ratio)

    @property
    def disk_all(self) -> float:
        """The smallest disk margin at any break, point and scale."""
        v = [d[0] for k, d in self.details.items() if k.startswith("disk@")]
        return min(v) if v else 0.0

    def penalised(self, weight: float = 10.0, disk_min: float | None = None) -> float:
        """Objective plus ``weight`` times every violation, for unconstrained refinement.

        With ``disk_min`` the disk-margin constraints are replaced by the epsilon
        constraint "smallest disk margin at every break >= disk_min"."""
        if disk_min is None:
            v = sum(max(0.0, -s) for s in self.slacks.values())
        else:
            v = sum(max(0.0, -s) for k, s in self.slacks.items() if not k.startswith("disk@"))
            v += max(0.0, 1.0 - self.disk_all / disk_min) if disk_min > 0 else 0.0
        ratio = self.rmse_ratio if math.isfinite(self.rmse_ratio) else 10.0
        return ratio + weight * min(v, 1e3)

    def describe_binding(self) -> str:
        """One sentence: the binding constraint, its value, bound and shortfall."""
        name = self.binding
        value, bound = self.details[name]
        if name.startswith(("stable", "steady state")) and self.slacks[name] < 0:
            what = "unstable" if name.startswith("stable") else "no unsaturated steady state"
            return f"{name}: {what}"
        short = "meets" if self.slacks[name] >= 0 else "misses"
        return (
            f"{name}: {value:.4g} against {bound:.4g} ({short} it by "
            f"{abs(value - bound):.3g}, slack {self.slacks[name]:+.3f})"
        )


def _set(lm, p: np.ndarray, block: str, name: str, value) -> None:
    a0 = lm.param_slices[lm.index(block)][0]
    for n, a, b in lm.block(block).param_slices:
        if n == name:
            p[a0 + a : a0 + b] = np.asarray(value, dtype=float).ravel()
            return
    raise KeyError(f"block {block!r} has no parameter {name!r}")


def loop_parameters(lm, design: WingParams) -> np.ndarray:
    """A closed loop's parameter vector (:func:`wingctl.system.loop_model`) with a
    design's knobs: the PI gains, the observer's Q, 1/R and leak rate.

    The loop is not rebuilt: a compiled simulator takes the vector as it is
    (:meth:`wingctl.sim.Simulator.integrate`, ``params``)."""
    roles = {b.info.get("role"): n for n, b in zip(lm.names, lm.blocks, strict=True)}
    obs = roles["observer"]
    ctrl = next(
        n for n, b in zip(lm.names, lm.blocks, strict=True)
        if "kp" in [s[0] for s in b.param_slices]
    )  # fmt: skip
    pv = lm.p0.copy()
    _set(lm, pv, ctrl, "kp", design.kp)
    _set(lm, pv, ctrl, "ki", design.ki)
    _set(lm, pv, obs, "Q", covariance_to_states(design.Q))
    _set(lm, pv, obs, "inv_R", 1.0 / design.R)
    _set(lm, pv, obs, "leak_rate", 0.0 if math.isinf(design.T_alpha) else 1.0 / design.T_alpha)
    return pv


class Evaluator:
    """The constraints and objective of designs on one wing (see the module notes).

    Parameters
    ----------
    setting : Setting
        Base configuration, spec, space and gust set.
    """

    def __init__(self, setting: Setting) -> None:
        self.setting = setting
        self.gusts = _gusts(setting.alpha_files)
        self.loop, self.lm, self.sim = _compiled(setting.params)
        self.sse_constant = _constant_sse(setting.params, setting.alpha_files)

    # -- objective -------------------------------------------------------------------

    def param_vector(self, design: WingParams) -> np.ndarray:
        """The compiled loop's parameter vector for a design's knobs."""
        return loop_parameters(self.lm, design)

    def rmse_ratio(self, design: WingParams) -> float:
        """Pooled controlled / constant-pressure lift RMSE on the gust set (inf: a run
        failed)."""
        pv = self.param_vector(design)
        F_ref = self.setting.params.F_ref
        sse = 0.0
        for t, alpha in self.gusts:
            U = np.vstack([np.full(t.size, F_ref), alpha, np.zeros(t.size)])
            M = np.ones((self.lm.m.numel(), t.size))
            try:
                x0 = trim_state(self.loop, U[:, 0], params=pv, model=self.lm)
                run = self.sim.integrate(t, U, M, x0, params=pv, name=self.loop.name)
            except (OperatingPointError, SimulationError):
                return math.inf
            F = np.asarray(run.outputs[list(self.loop.output_labels).index("F_l")])
            if not np.all(np.isfinite(F)):
                return math.inf
            sse += float(np.sum((F - F_ref) ** 2))
        return math.sqrt(sse / sum(self.sse_constant))

    # -- constraints -----------------------------------------------------------------
    def constraints(self, design: WingParams):
        """:func:`margin_constraints` of a design against this setting's spec."""
        return margin_constraints(design, self.setting.spec)

    def static_scales(self, design: WingParams) -> dict[float, str]:
        """Whether the loop with a truly miscalibrated e-skin (scale g at both ends of the
        spec's range) has an unsaturated steady state at alpha = 0: "ok", or why not.

        Reported, not constrained: the observer reads a scale error as a disturbance
        (12 times amplified) and the lift inversion moves the pressure far
        (docs/paper-notes.md T3)."""
        spec, out = self.setting.spec, {}
        for g in (spec.eskin_scale_min, spec.eskin_scale_max):
            try:
                Analyser(design, sensor=eskin(design, scale=g)).operating_point(design.F_ref, 0.0)
                out[g] = "ok"
            except UnreachableLiftError:
                out[g] = "saturates"
            except OperatingPointError:
                out[g] = "no steady state"
        return out

    # -- one design ------------------------------------------------------------------
    def evaluate_params(self, design: WingParams, values: dict | None = None) -> Evaluation:
        """Constraints and objective of a configuration."""
        values = self.setting.space.values_of(design) if values is None else values
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", WingctlWarning)
            slacks, details, disk, err = self.constraints(design)
            ratio = self.rmse_ratio(design)
        return Evaluation(dict(values), ratio, slacks, details, disk, err)

    def evaluate(self, u) -> Evaluation:
        """Constraints and objective of a point of the unit cube."""
        space = self.setting.space
        values = space.to_values(u)
        return self.evaluate_params(space.apply(self.setting.params, values), values)


def _gusts(files: tuple[str, ...]) -> list[tuple[np.ndarray, np.ndarray]]:
    if not files:
        t = PAPER_GUSTS.time(GUST_DT)
        return [(t, PAPER_GUSTS.alpha(t))]
    from ..io import read_time_series

    out = []
    for f in files:
        d = read_time_series(f, "alpha")
        out.append((np.asarray(d["t"], float), np.asarray(d["alpha"], float)))
    return out


@lru_cache(maxsize=2)
def _compiled(params: WingParams):
    """(loop, loop model, compiled simulator) of a wing's closed loop, built once per
    process (a memo of a pure construction)."""
    loop = closed_loop(params)
    lm = loop_model(loop)
    return loop, lm, Simulator(lm, rtol=1e-6)


@lru_cache(maxsize=4)
def _constant_sse(params: WingParams, files: tuple[str, ...]) -> tuple[float, ...]:
    """Sum of squared lift errors at constant pressure, N^2, per gust file (it does not
    depend on the design: computed once)."""
    out = []
    for t, alpha in _gusts(files):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", WingctlWarning)
            r = simulate(constant_pressure_loop(params), t, {"alpha": alpha}, "trim")
        F = np.asarray(r.outputs[list(r.output_labels).index("F_l")])
        out.append(float(np.sum((F - params.F_ref) ** 2)))
    return tuple(out)


@lru_cache(maxsize=2)
def evaluator(setting: Setting) -> Evaluator:
    """The evaluator of a setting, built once per process (a memo of a pure
    construction: forked search workers inherit it)."""
    return Evaluator(setting)
