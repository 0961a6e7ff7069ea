"""What every section of the report may share: the wing, its spec, and the studies run once.

:class:`ReportContext` computes each study the first time a section asks
for it and keeps it, so the executive summary, the gust section and the
spec table all read the same run.  A section that needs a result no other
section has computes it in its own module, or shares it with
:meth:`ReportContext.shared`.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis import Analyser
from ..analysis.break_sweep import break_sweep
from ..model.fits import load_table_i, read_equilibrium_table
from ..params import WingParams
from ..params.spec import DesignSpec
from ..studies import scenarios
from ..studies.compliance import Compliance, SpecLine, check_design
from ..studies.plant_uncertainty import uncertainty_study

__all__ = ["STATICS_SECTIONS", "ReportContext", "Validation"]

#: Columns of an equilibrium table (theta, alpha: rad; P: Pa; F_l: N).
_EQ_COLUMNS = ("theta", "alpha", "P", "F_l")

#: The TOML sections of WingParams that determine the wing's equilibria, so its Table I.
STATICS_SECTIONS = ("geometry", "material", "flow", "lift_fit")

#: Monte Carlo runs of the report: about 25 ms each on the compiled path, plus the
#: constant-pressure comparison (about 10 ms), so 200 runs cost some 8 s on 2 cores.
MONTECARLO_RUNS = 200


@dataclasses.dataclass(frozen=True)
class Validation:
    """Equilibrium data to validate the wing against, or why there is none.

    Attributes
    ----------
    table : dict of ndarray or None
        Columns theta (rad), alpha (rad), P (Pa), F_l (N).
    label : str
        Where the data come from (a file name, or "Table I of the paper").
    reason : str
        Why there is no data (empty when there is).
    """

    table: dict | None
    label: str
    reason: str = ""


class ReportContext:
    """The inputs of a report and its studies, each computed once on first use.

    Parameters
    ----------
    params : WingParams
        The wing and its design.
    spec : DesignSpec
        The requirements the design is judged against.
    validation_data : str or Path, optional
        Equilibrium data of this wing (CSV: theta, alpha, P, F_l).  Without it,
        the paper's Table I is used only for the paper's own wing.
    sensitivity : dict, optional
        A precomputed gust-sensitivity table.
    montecarlo_runs : int
        Runs of the plant-uncertainty study.
    sections : sequence, optional
        The report's sections (their extra spec lines join the verdict).
    calibration : sequence of str or Path, optional
        Results of ``wingctl calibrate --json`` for this wing: the Calibration
        chapter shows them, the model is validated against their data (never
        the paper's Table I), and the plant uncertainty is their covariance.
    calibration_entries : dict, optional
        The configuration's ``[calibration]`` table (what was fitted, with SEs).
    sampling : wingctl.sampled.Sampling, optional
        The digital implementation to judge (``wingctl report --sample-rate``); None:
        the continuous loop.  Kept for the sections (:attr:`sampling`).
    eskin : (float, float)
        The e-skin reading's scale g and bias b (rad) to judge; ``(1, 0)``: ideal.
    """

    def __init__(
        self,
        params: WingParams,
        spec: DesignSpec | None = None,
        *,
        validation_data: str | Path | None = None,
        sensitivity: dict | None = None,
        montecarlo_runs: int = MONTECARLO_RUNS,
        sections=(),
        calibration=(),
        calibration_entries: dict | None = None,
        sampling=None,
        eskin: tuple[float, float] = (1.0, 0.0),
    ) -> None:
        self.params = params
        self.spec = DesignSpec() if spec is None else spec
        self.validation_data = None if validation_data is None else Path(validation_data)
        # read (and check) a user's data now, before any study runs
        self._data = (
            None if self.validation_data is None else read_equilibrium_table(self.validation_data)
        )
        self._sensitivity = sensitivity
        self.montecarlo_runs = montecarlo_runs
        self.sections = tuple(sections)
        self._shared: dict[str, Any] = {}
        # calibration results (wingctl calibrate --json), read and checked before any study
        self.calibration_files = tuple(Path(c) for c in calibration)
        self.calibration_results = _read_results(self.calibration_files)
        self.calibration_entries = dict(calibration_entries or {})
        self.sampling = sampling
        self.eskin = (float(eskin[0]), float(eskin[1]))

    def shared(self, key: str, factory: Callable[[], Any]) -> Any:
        """A result shared between sections: ``factory()`` the first time, then kept."""
        if key not in self._shared:
            self._shared[key] = factory()
        return self._shared[key]

    # -- the paper's studies ---------------------------------------------------------------
    @cached_property
    def observer_test(self):
        return scenarios.observer_test(self.params)

    @cached_property
    def steps(self):
        return scenarios.steps(self.params)

    @cached_property
    def sweep(self) -> dict:
        return scenarios.steady_state_sweep(self.params)

    @cached_property
    def gusts(self):
        return scenarios.gust_study(self.params)

    @cached_property
    def sensitivity(self) -> dict:
        if self._sensitivity is not None:
            return self._sensitivity
        return scenarios.gust_sensitivity(self.params)

    # -- linear analysis ------------------------------------------------------------------
    @cached_property
    def analyser(self) -> Analyser:
        return Analyser(self.params)

    @cached_property
    def analysis(self):
        """The linear analysis at the design point (F_ref, alpha = 0)."""
        return self.analyser.analyse(self.params.F_ref, 0.0)

    @cached_property
    def envelope(self):
        """The envelope, from the same linearisations as :attr:`margins`."""
        return self.margins.envelope

    @cached_property
    def margins(self):
        """Margins at every break over the envelope (:func:`break_sweep`)."""
        return break_sweep(analyser=self.analyser, workers=min(4, os.cpu_count() or 1))

    # -- judgement ------------------------------------------------------------------------
    @cached_property
    def compliance(self) -> Compliance:
        """The spec judged on the studies, with the lines of every section that adds some."""
        base = check_design(
            self.params,
            self.spec,
            gusts=self.gusts,
            steps=self.steps,
            sweep=self.sweep,
            margins=self.margins,
        )
        extra: list[SpecLine] = []
        for s in self.sections:
            if s.spec_lines is not None:
                extra += list(s.spec_lines(self))
        return Compliance(base.lines + tuple(extra))

    @cached_property
    def uncertainty(self):
        """The Monte Carlo over plant uncertainty on the gust set, each run judged: the
        calibration's covariance when there is one, else the default spread."""
        from ..studies.montecarlo import Uncertainty

        dist = self.calibration_distribution
        unc = None if dist is None else Uncertainty.from_calibration(dist)
        return uncertainty_study(self.params, self.spec, n=self.montecarlo_runs, uncertainty=unc)

    # -- calibration ----------------------------------------------------------------------
    @property
    def calibrated(self) -> bool:
        """Whether this configuration was calibrated (a [calibration] table or results)."""
        return bool(self.calibration_entries or self.calibration_results)

    @cached_property
    def calibration_distribution(self):
        """The calibrated parameters' joint distribution, or None.

        A stage-3 result made with ``--upstream`` already holds the earlier stages'
        parameters jointly: results are taken from the last stage back, each one
        whose parameters are not covered yet (docs/paper-notes.md C9).
        """
        from ..calibrate.distribution import ParameterDistribution, combine

        parts, seen = [], set()
        for r in reversed(self.calibration_results):
            d = r.get("distribution")
            if not d or not r.get("identifiable"):
                continue
            dist = ParameterDistribution.from_dict(d, r["data_file"])
            if seen.isdisjoint(dist.names):
                parts.append(dist)
                seen.update(dist.names)
        return combine(parts[::-1]) if parts else None

    # -- validation data ------------------------------------------------------------------
    def differs_from_paper(self) -> list[str]:
        """Fields of :data:`STATICS_SECTIONS` in which the wing is not the paper's."""
        paper = WingParams()
        out = []
        for f in dataclasses.fields(WingParams):
            if f.metadata.get("section") in STATICS_SECTIONS:
                a, b = getattr(self.params, f.name), getattr(paper, f.name)
                same = a == b or (
                    isinstance(a, float) and isinstance(b, float) and math.isclose(a, b)
                )
                if not same:
                    out.append(f.name)
        return out

    @cached_property
    def validation(self) -> Validation:
        """The data this wing is validated against, or why there is none.

        A calibrated wing is validated against its own data: ``--validation-data``,
        else the equilibria of its stage-2 calibration; never the paper's Table I.
        """
        if self._data is not None:
            return Validation(self._data, self.validation_data.name)
        eq = [r for r in self.calibration_results if r["stage"] == "equilibria"]
        if eq:
            rows = eq[-1]["tables"]["residuals"]
            table = {k: np.array([row[k] for row in rows], float) for k in _EQ_COLUMNS}
            return Validation(table, f"{Path(eq[-1]['data_file']).name} (its calibration data)")
        if self.calibrated:
            return Validation(
                None,
                "",
                "This configuration is calibrated (its Calibration chapter judges the model "
                "on the calibration's own data); Table I was measured on the paper's wing. "
                "Give this wing's equilibria with --validation-data CSV, or its stage-2 "
                "result with --calibration.",
            )
        changed = self.differs_from_paper()
        if not changed:
            return Validation(load_table_i(), "Table I of the paper")
        return Validation(
            None,
            "",
            "Table I was measured on the paper's wing, and this configuration changes "
            + ", ".join(changed)
            + ". Give this wing's equilibria with wingctl report --validation-data CSV "
            "(columns theta, alpha, P, F_l).",
        )


def _read_results(paths) -> list[dict]:
    """Calibration results from their JSON files, in stage order; a file that is not one is
    a ParameterError naming it."""
    import json

    from ..calibrate.config import STAGES
    from ..errors import ParameterError

    out = []
    for p in paths:
        try:
            r = json.loads(Path(p).read_text(encoding="utf-8"))
        except OSError as exc:
            raise ParameterError(f"{p}: cannot read ({exc.strerror})") from None
        except json.JSONDecodeError as exc:
            raise ParameterError(f"{p}, line {exc.lineno}: not JSON ({exc.msg})") from None
        if not isinstance(r, dict) or r.get("stage") not in STAGES or "fits" not in r:
            raise ParameterError(
                f"{p}: not a calibration result (write one with wingctl calibrate STAGE --json)"
            )
        out.append(r)
    return sorted(out, key=lambda r: STAGES.index(r["stage"]))
