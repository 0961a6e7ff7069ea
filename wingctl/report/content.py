"""Everything the design report shows: each section's numbers (formatted) and figures.

:func:`collect` builds a :class:`~wingctl.report.context.ReportContext`
for one wing and asks every section (:mod:`wingctl.report.sections`) for
its data and figures.  The typst templates only lay them out.
"""

from __future__ import annotations

import hashlib
import warnings
from importlib import metadata
from pathlib import Path
from typing import Any

from ..disturbances.gusts import PAPER_GUSTS
from ..errors import SaturationWarning
from ..params import WingParams
from ..params.spec import DesignSpec
from .context import MONTECARLO_RUNS, ReportContext
from .format import g
from .sections import discover

__all__ = ["collect", "config_hash"]


def _versions() -> dict[str, str]:
    out = {}
    for pkg in ("wingctl", "control", "numpy", "scipy", "matplotlib"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:  # pragma: no cover
            out[pkg] = "unknown"
    return out


def config_hash(params: WingParams, spec: DesignSpec | None = None) -> str:
    """A short hash of everything that determines the report's content.

    The wing's TOML text, its specification, the gust family and the versions
    of wingctl and its numerical dependencies: the same inputs give the same
    hash (and PDF).
    """
    h = hashlib.sha256()
    h.update(params.to_toml().encode())
    h.update((DesignSpec() if spec is None else spec).to_toml().encode())
    h.update(repr(PAPER_GUSTS).encode())
    h.update(repr(sorted(_versions().items())).encode())
    return h.hexdigest()[:16]


def collect(
    params: WingParams | None = None,
    *,
    spec: DesignSpec | None = None,
    validation_data: str | Path | None = None,
    sensitivity: dict | None = None,
    montecarlo_runs: int = MONTECARLO_RUNS,
    calibration=(),
    calibration_entries: dict | None = None,
    sampling=None,
    eskin: tuple[float, float] = (1.0, 0.0),
) -> tuple[dict[str, Any], dict[str, Any]]:
    """Run every study of the report for one wing.

    Parameters
    ----------
    params : WingParams, optional
        The wing (default the paper's).
    spec : DesignSpec, optional
        The requirements (default :class:`DesignSpec()`).
    validation_data : str or Path, optional
        This wing's equilibrium data (CSV: theta, alpha, P, F_l).
    sensitivity : dict, optional
        A precomputed :func:`wingctl.studies.scenarios.gust_sensitivity` result.
    montecarlo_runs : int
        Runs of the plant-uncertainty chapter.
    calibration : sequence of str or Path
        Calibration results of this wing (``wingctl calibrate --json``).
    calibration_entries : dict, optional
        The configuration's ``[calibration]`` table.
    sampling, eskin : optional
        The digital implementation and e-skin reading to judge (see
        :class:`~wingctl.report.context.ReportContext`).

    Returns
    -------
    data : dict
        JSON-serialisable content: one entry per section (by name), the list
        ``sections`` in report order, and the title page's fields.
    figures : dict of str to matplotlib.figure.Figure
        Keyed ``<section>-<figure>``.
    """
    p = WingParams() if params is None else params
    sections = sorted(discover(), key=lambda s: (s.order, s.name))
    ctx = ReportContext(
        p,
        spec,
        validation_data=validation_data,
        sensitivity=sensitivity,
        montecarlo_runs=montecarlo_runs,
        sections=sections,
        calibration=calibration,
        calibration_entries=calibration_entries,
        sampling=sampling,
        eskin=eskin,
    )
    data: dict[str, Any] = {
        "name": p.name,
        "hash": config_hash(p, ctx.spec),
        "versions": ", ".join(f"{k} {v}" for k, v in _versions().items()),
        "F_ref": g(p.F_ref),
        "sections": [s.name for s in sections],
    }
    figures: dict[str, Any] = {}
    # the report shows saturation itself (time at a limit, shaded intervals)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SaturationWarning)
        for s in sections:
            d, figs = s.collect(ctx)
            data[s.name] = d
            figures.update({f"{s.name}-{k}": f for k, f in figs.items()})
        data["verdict"] = ctx.compliance.verdict
    return data, figures
