"""``wingctl report``: the PDF design report of a wing."""

from __future__ import annotations

from ._main import add_config, load_params


def register(sub) -> None:
    p = sub.add_parser("report", help="build the PDF design report (typst, no network)")
    add_config(p)
    p.add_argument(
        "-o",
        "--output",
        metavar="PATH",
        help="PDF to write (default reports/out/wingctl-report.pdf)",
    )
    p.add_argument("--png", metavar="PATH", help="also write the first page as PNG")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..report import build_report

    path = build_report(load_params(args.config), args.output, png=args.png)
    print(path)
    return 0
