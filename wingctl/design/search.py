"""The tuner's search: Sobol screening, then epsilon-constraint Nelder-Mead refinement.

1. **Screen**: ``n_screen`` points of a scrambled Sobol sequence in the unit
   cube of the design space (:mod:`scipy.stats.qmc`, seeded), each evaluated
   (:mod:`.evaluate`).
2. **Refine**: the epsilon-constraint method traces the Pareto front of RMSE
   ratio against e-skin disk margin.  For each of :data:`N_LEVELS` levels eps
   of the disk margin (from a third of the spec's ``disk_margin_min`` up to 1.5
   to 2 times it, as far as the screen reached) and at the spec's own bound,
   Nelder-Mead with bounds (:func:`scipy.optimize.minimize`) minimises the
   penalised objective (:meth:`Evaluation.penalised`: the ratio plus 10 times
   every violation of the other constraints and the shortfall of the smallest
   disk margin at any break below eps), started from the screened point best at
   that level.  The remaining budget is shared equally between levels.

3. **Verify**: the continuous-feasible designs, best first, are checked on the
   sampled loop (:func:`.constraints.sampled_constraints`: ZOH and latency exact
   on the discrete linearisation); the first that meets the spec there too is the
   chosen one.

Every evaluated design is kept: the front (:func:`.pareto.pareto_mask`) is taken
over all of them.  Tasks run in forked processes (:func:`wingctl.studies.pool.local_map`),
each level's refinement sequentially inside one task, so the result depends on the
seed and the budget only, not on the number of workers.  Ctrl-C stops the workers
and raises ``KeyboardInterrupt`` in the caller.
"""

from __future__ import annotations

import dataclasses
import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize
from scipy.stats import qmc

from ..studies.pool import local_map
from .constraints import sampled_constraints
from .evaluate import Evaluation, Setting, evaluator
from .pareto import pareto_mask

__all__ = ["N_LEVELS", "TuneResult", "tune"]

#: Disk-margin levels of the epsilon-constraint refinement.
N_LEVELS = 4

#: Fraction of the budget spent on the Sobol screen.
SCREEN_FRACTION = 0.5

#: Continuous-feasible designs, best first, checked on the sampled loop before giving up.
SAMPLED_CANDIDATES = 12

#: Edge of Nelder-Mead's initial simplex in the unit cube (a tenth of each knob's decades).
SIMPLEX_STEP = 0.1


@dataclass
class TuneResult:
    """Every design the tuner evaluated, the chosen one and the paper's.

    Attributes
    ----------
    setting : Setting
        What was tuned.
    evaluations : list of Evaluation
        Every design, screen first (Sobol order), then each level's refinement.
    paper : Evaluation
        The base configuration's own design (the paper's, by default).
    chosen : Evaluation or None
        The design with the lowest RMSE ratio that meets the spec both in the
        continuous screen and on the sampled loop (its ``slacks`` hold both); None
        if none does.
    closest : Evaluation
        The design with the largest smallest slack (nearest to feasible).
    front : ndarray of bool
        Pareto mask over ``evaluations`` of the designs meeting every constraint but
        the disk margins (all designs when none does): RMSE ratio against e-skin
        disk margin.
    seconds : float
        Wall time of the search, s.
    checked : list of Evaluation
        The continuous-feasible designs checked on the sampled loop, best first.
    paper_sampled : Evaluation or None
        The base design with its sampled-loop constraints.
    """

    setting: Setting
    evaluations: list[Evaluation]
    paper: Evaluation
    chosen: Evaluation | None
    closest: Evaluation
    front: np.ndarray = field(repr=False)
    seconds: float = 0.0
    checked: list[Evaluation] = field(default_factory=list, repr=False)
    paper_sampled: Evaluation | None = None

    @property
    def feasible(self) -> np.ndarray:
        """Which evaluations meet every constraint."""
        return np.array([e.feasible for e in self.evaluations], dtype=bool)


def _screen(args) -> list[Evaluation]:
    from ..sim.threads import single_threaded_blas

    setting, points = args
    ev = evaluator(setting)
    with single_threaded_blas():
        return [ev.evaluate(u) for u in points]


def _refine(args) -> list[Evaluation]:
    from ..sim.threads import single_threaded_blas

    setting, u0, eps, maxfev = args
    ev = evaluator(setting)
    seen: list[Evaluation] = []

    def f(u):
        e = ev.evaluate(u)
        seen.append(e)
        return e.penalised(disk_min=eps)

    d = len(u0)
    simplex = [np.asarray(u0, float)]
    for i in range(d):
        v = simplex[0].copy()
        v[i] = v[i] + SIMPLEX_STEP if v[i] + SIMPLEX_STEP <= 1.0 else v[i] - SIMPLEX_STEP
        simplex.append(v)
    with single_threaded_blas(), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        minimize(
            f,
            u0,
            method="Nelder-Mead",
            bounds=[(0.0, 1.0)] * d,
            options={
                "maxfev": maxfev,
                "initial_simplex": np.array(simplex),
                "xatol": 1e-3,
                "fatol": 1e-4,
            },
        )
    return seen


def _levels(evals: list[Evaluation], base: float) -> list[float]:
    """Disk-margin levels: below, at and above the spec's bound (up to the best screened)."""
    top = max([e.disk_all for e in evals if e.relaxed_feasible] or [0.0])
    hi = max(1.5 * base, min(0.9 * top, 2.0 * base))  # the front near the spec matters
    return [float(v) for v in np.linspace(base / 3.0, hi, N_LEVELS)] + [float(base)]


def _start(evals: list[Evaluation], units: list[np.ndarray], eps: float) -> np.ndarray:
    scores = [e.penalised(disk_min=eps) for e in evals]
    return units[int(np.argmin(scores))]


def tune(
    setting: Setting | None = None,
    budget: int = 320,
    seed: int = 0,
    workers: int = 1,
    *,
    progress: Callable[[str], None] | None = None,
) -> TuneResult:
    """Search the design space for the lowest RMSE ratio meeting the spec's margins.

    Parameters
    ----------
    setting : Setting, optional
        Wing, spec, space and gust set (default: the paper's, default spec).
    budget : int
        Designs to evaluate (>= 8); each costs about 3 s on one core (nine
        linearisations with three break margins, one compiled gust run per file).
    seed : int
        Seed of the scrambled Sobol sequence; the result depends on it and on
        ``budget`` only.
    workers : int
        Processes (>= 1).
    progress : callable, optional
        Called with a one-line message after each stage.

    Returns
    -------
    TuneResult
    """
    setting = Setting() if setting is None else setting
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 8:
        raise ValueError(f"budget = {budget!r} must be an integer >= 8")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers = {workers!r} must be an integer >= 1")
    say = progress or (lambda msg: None)
    t0 = time.perf_counter()
    ev = evaluator(setting)  # built here first: forked workers inherit it
    paper = ev.evaluate_params(setting.params)
    space = setting.space
    n_screen = max(4, round(SCREEN_FRACTION * budget))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # n not a power of 2: balance is fine
        units = list(qmc.Sobol(space.dim, scramble=True, seed=seed).random(n_screen))
    size = -(-n_screen // max(1, 4 * workers))
    chunks = [(setting, units[i : i + size]) for i in range(0, n_screen, size)]
    screened: list[Evaluation] = []
    for part in local_map(_screen, chunks, workers, ordered=True):
        screened += part
    n_ok = sum(e.feasible for e in screened)
    say(f"screen: {n_screen} designs, {n_ok} feasible ({time.perf_counter() - t0:.0f} s)")
    units = [space.to_unit(e.values) for e in screened]
    levels = _levels(screened, setting.spec.disk_margin_min)
    levels = sorted(set(levels))
    maxfev = max(1, (budget - n_screen) // len(levels))
    tasks = [(setting, _start(screened, units, eps), eps, maxfev) for eps in levels]
    refined: list[Evaluation] = []
    for part in local_map(_refine, tasks, workers, ordered=True):
        refined += part
    evals = screened + refined
    say(
        f"refine: {len(refined)} designs at disk-margin levels "
        f"{', '.join(f'{v:.2f}' for v in levels)} ({time.perf_counter() - t0:.0f} s)"
    )
    feasible = sorted((e for e in evals if e.feasible), key=lambda e: (e.rmse_ratio, -e.margin))
    chosen, checked = _verify_sampled(setting, feasible, say)
    closest = max(evals, key=lambda e: (e.margin, -e.rmse_ratio))
    # the front of the designs meeting every constraint but the disk margins (the
    # trade-off against the disk margin); with none, of all
    any_relaxed = any(e.relaxed_feasible for e in evals)
    ratio = np.array(
        [e.rmse_ratio if e.relaxed_feasible or not any_relaxed else math.nan for e in evals]
    )
    front = pareto_mask(ratio, [e.eskin_disk for e in evals])
    paper_sampled = _with_sampled(setting, paper, setting.params)
    return TuneResult(
        setting, evals, paper, chosen, closest, front, time.perf_counter() - t0,
        checked=checked, paper_sampled=paper_sampled,
    )  # fmt: skip


def _with_sampled(setting: Setting, e: Evaluation, design=None) -> Evaluation:
    """The evaluation with the sampled loop's constraints added (:func:`sampled_constraints`)."""
    design = setting.space.apply(setting.params, e.values) if design is None else design
    slacks, details = sampled_constraints(design, setting.spec)
    return dataclasses.replace(e, slacks={**e.slacks, **slacks}, details={**e.details, **details})


def _verify_sampled(setting: Setting, feasible: list[Evaluation], say):
    """The best continuous-feasible design whose sampled loop also meets the spec (tried in
    order of RMSE ratio, at most :data:`SAMPLED_CANDIDATES`), and every design checked."""
    checked: list[Evaluation] = []
    for e in feasible[:SAMPLED_CANDIDATES]:
        full = _with_sampled(setting, e)
        checked.append(full)
        if full.feasible:
            say(
                f"sampled check: candidate {len(checked)} (ratio {e.rmse_ratio:.4f}) meets the "
                f"spec at {setting.spec.sample_rate_hz:g} Hz, {1e3 * setting.spec.latency_s:g} ms"
            )
            return full, checked
    if checked:
        say(f"sampled check: none of the {len(checked)} best designs meets the spec sampled")
    return None, checked
