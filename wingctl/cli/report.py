"""``wingctl report``: the PDF design report of a wing, judged against its [spec]."""

from __future__ import annotations

import os

from ._main import add_config, add_hydro, load_params
from .options import add_numeric
from .outputs import add_force, add_input, add_output
from .sampling import add_sampling, sampling_from


def _default_output():
    from ..report.build import DEFAULT_OUTPUT

    return DEFAULT_OUTPUT


def register(sub) -> None:
    p = sub.add_parser(
        "report",
        help="build the PDF design report (typst, no network)",
        description="Build the PDF design report of a wing: the paper's studies for it, "
        "judged line by line against the [spec] table of its configuration (defaults: "
        "wingctl.params.spec.DesignSpec, docs/spec.md).",
    )
    add_config(p, help="wing configuration (TOML), with an optional [spec] table")
    add_hydro(p)
    add_output(
        p,
        "-o",
        "--output",
        dest="output",
        metavar="PATH",
        help="PDF to write (default reports/out/wingctl-report.pdf, its folder created)",
        default=_default_output,
    )
    p.add_argument(
        "--validation-data",
        metavar="CSV",
        help="this wing's measured equilibria (columns theta, alpha, P, F_l; rad, rad, Pa, "
        "N) to validate the model against; without it only the paper's own wing is "
        "validated (against Table I)",
    )
    add_input(p, "validation_data", "--validation-data")
    p.add_argument(
        "--calibration",
        action="append",
        default=[],
        metavar="RESULT.json",
        help="a calibration result of this wing (wingctl calibrate STAGE --json; repeat for "
        "each stage): a Calibration chapter with the data against the fitted model, "
        "validation on those data (never the paper's Table I), and the calibrated "
        "covariance as the plant uncertainty",
    )
    add_output(
        p,
        "--png",
        dest="png",
        metavar="PATH",
        help="also write page --png-page as PNG; a PATH containing {page} gets every page "
        "(written in place)",
    )
    add_numeric(
        p,
        "--png-page",
        default=1,
        what="the page --png writes (1 the title page, 2 the executive summary)",
    )
    add_sampling(p)
    add_force(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ..files import temporary_path
    from ..params.spec import DesignSpec
    from ..report import build_report
    from ..report.build import template_dir

    template_dir()  # a missing template is an error before the studies run
    from ..params.toml import calibration_from_toml

    params = load_params(args.config, args)
    spec = DesignSpec.from_toml(args.config) if args.config else None
    entries = calibration_from_toml(args.config) if args.config else {}
    sampling = sampling_from(args, params)
    every_page = bool(args.png) and "{page}" in args.png
    pdf = temporary_path(args.output)
    png = args.png if every_page else (args.png and temporary_path(args.png))
    try:
        build_report(
            params,
            pdf,
            spec=spec,
            validation_data=args.validation_data,
            png=png,
            png_page=args.png_page,
            calibration=args.calibration,
            calibration_entries=entries,
            sampling=sampling,
            eskin=(args.eskin_scale, args.eskin_bias),
        )
        if png and not every_page:
            os.replace(png, os.path.realpath(args.png))
        os.replace(pdf, os.path.realpath(args.output))
    finally:
        for tmp in (pdf, None if every_page else png):
            if tmp:
                tmp.unlink(missing_ok=True)
    print(args.output)
    return 0
