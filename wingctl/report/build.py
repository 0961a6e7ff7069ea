"""Build the PDF design report with typst, in-process and reproducibly.

Same inputs, same bytes:
- figures are SVG with a fixed hash salt, no date and text as paths;
- the PDF has no date;
- fonts come from typst's embedded set (system fonts are ignored);
- nothing is fetched from the network (no typst packages).

typst's own warnings (an unknown font, a layout that did not converge, ...)
are passed on as :class:`ReportWarning`, so nothing goes wrong silently.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import warnings
from pathlib import Path

import matplotlib

from ..errors import WingctlWarning
from ..params import WingParams
from ..params.spec import DesignSpec
from .content import collect
from .context import MONTECARLO_RUNS

__all__ = ["DEFAULT_OUTPUT", "ReportWarning", "build_report", "render", "template_dir"]

#: Default output path, relative to the working directory.
DEFAULT_OUTPUT = Path("reports") / "out" / "wingctl-report.pdf"

_ROOT = Path(__file__).resolve().parents[2]


class ReportWarning(WingctlWarning):
    """typst warned while compiling the report (its message is passed on)."""


def template_dir() -> Path:
    """The typst templates: ``$WINGCTL_TEMPLATES`` or ``reports/templates`` of the checkout."""
    env = os.environ.get("WINGCTL_TEMPLATES")
    path = Path(env) if env else _ROOT / "reports" / "templates"
    if not (path / "report.typ").is_file():
        raise FileNotFoundError(
            f"report template not found in {path}; set WINGCTL_TEMPLATES to the folder "
            "holding report.typ (wingctl's reports/templates)"
        )
    return path


def _save_svg(fig, path: Path) -> None:
    with matplotlib.rc_context({"svg.hashsalt": "wingctl", "svg.fonttype": "path"}):
        fig.savefig(path, format="svg", metadata={"Date": None})


def _compile(build: Path, **kw):
    import typst

    return typst.compile_with_warnings(
        str(build / "report.typ"), root=str(build), ignore_system_fonts=True, **kw
    )


def build_report(
    params: WingParams | None = None,
    output: str | Path | None = None,
    *,
    spec: DesignSpec | None = None,
    validation_data: str | Path | None = None,
    png: str | Path | None = None,
    png_page: int = 1,
    png_ppi: float = 60.0,
    sensitivity: dict | None = None,
    montecarlo_runs: int = MONTECARLO_RUNS,
    calibration=(),
    calibration_entries: dict | None = None,
    sampling=None,
    eskin: tuple[float, float] = (1.0, 0.0),
) -> Path:
    """Write the PDF design report of one wing.

    Parameters
    ----------
    params : WingParams, optional
        The wing (default the paper's).  Its ``name`` titles the report.
    output : str or Path, optional
        PDF path; default :data:`DEFAULT_OUTPUT`.  Parent folders are created.
    spec : DesignSpec, optional
        The requirements the design is judged against (default the documented
        defaults; ``DesignSpec.from_toml(config)`` reads a config's ``[spec]``).
    validation_data : str or Path, optional
        Equilibrium data of this wing (CSV: theta, alpha, P, F_l); without
        it only the paper's own wing is validated (against Table I).
    png : str or Path, optional
        Also write page ``png_page`` as a PNG here; a path containing
        ``{page}`` gets every page, e.g. ``out/page-{page}.png``.
    png_page : int
        Page of the single PNG, 1-based.
    png_ppi : float
        Resolution of the PNGs.
    sensitivity : dict, optional
        A precomputed gust-sensitivity table (see
        :func:`wingctl.studies.scenarios.gust_sensitivity`).
    montecarlo_runs : int
        Runs of the plant-uncertainty chapter.
    calibration : sequence of str or Path
        Calibration results of this wing (``wingctl calibrate --json``): a
        Calibration chapter, validation on their data, their covariance as the
        plant uncertainty.
    calibration_entries : dict, optional
        The configuration's ``[calibration]`` table.
    sampling, eskin : optional
        The digital implementation and e-skin reading to judge (passed to the
        sections' :class:`~wingctl.report.context.ReportContext`).

    Returns
    -------
    Path
        The PDF written.

    Warns
    -----
    ReportWarning
        For every warning typst gives while compiling.
    """
    if isinstance(png_page, bool) or not isinstance(png_page, int) or png_page < 1:
        raise ValueError(f"png_page = {png_page!r} must be a page number >= 1")
    p = WingParams() if params is None else params
    out = Path(DEFAULT_OUTPUT if output is None else output)
    data, figures = collect(
        p,
        spec=spec,
        validation_data=validation_data,
        sensitivity=sensitivity,
        montecarlo_runs=montecarlo_runs,
        calibration=calibration,
        calibration_entries=calibration_entries,
        sampling=sampling,
        eskin=eskin,
    )
    pdf = render(data, figures, png=png, png_page=png_page, png_ppi=png_ppi)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(pdf)
    return out


def render(
    data: dict,
    figures: dict,
    *,
    png: str | Path | None = None,
    png_page: int = 1,
    png_ppi: float = 60.0,
) -> bytes:
    """Lay out collected content (:func:`~wingctl.report.collect`) with typst: the PDF bytes.

    See :func:`build_report` for ``png``, ``png_page`` and ``png_ppi``; typst's
    warnings are passed on as :class:`ReportWarning`.
    """
    with tempfile.TemporaryDirectory(prefix="wingctl-report-") as tmp:
        build = Path(tmp)
        shutil.copytree(template_dir(), build, dirs_exist_ok=True)
        (build / "data.json").write_text(
            json.dumps(data, indent=1, sort_keys=True), encoding="utf-8"
        )
        for name, fig in figures.items():
            _save_svg(fig, build / f"{name}.svg")
        pdf, typst_warnings = _compile(build)
        for w in typst_warnings:
            warnings.warn(f"typst: {w.message}", ReportWarning, stacklevel=2)
        if png is not None:
            pages, _ = _compile(build, format="png", ppi=png_ppi)
            pages = pages if isinstance(pages, list) else [pages]
            _write_png(pages, str(png), png_page)
    return pdf


def _write_png(pages: list[bytes], png: str, page: int) -> None:
    if "{page}" in png:
        for i, b in enumerate(pages, start=1):
            path = Path(png.format(page=f"{i:02d}"))
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(b)
        return
    if not 1 <= page <= len(pages):
        raise ValueError(f"png_page = {page} is not a page of the report (1 to {len(pages)})")
    Path(png).parent.mkdir(parents=True, exist_ok=True)
    Path(png).write_bytes(pages[page - 1])
