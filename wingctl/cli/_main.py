"""The ``wingctl`` command line.

Every bad input (an unreachable reference, a malformed file, a parameter out
of range) ends with exit status 2 and one line on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Sequence

from .params import WingParams
from .simulate import SimulationError

__all__ = ["main"]


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and exit status 2."""

    def error(self, message: str):  # type: ignore[override]
        raise _UsageError(f"{self.prog}: {message}")


class _UsageError(Exception):
    pass


def _finite(kind: str) -> Callable[[str], float]:
    def conv(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{kind} must be a number, got {text!r}") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{kind} must be finite, got {text!r}")
        return v

    return conv


def _load_params(path: str | None) -> WingParams:
    return WingParams() if path is None else WingParams.from_toml(path)


# -- commands ------------------------------------------------------------------------------
def _cmd_trim(args: argparse.Namespace) -> int:
    from .physics.statics import trim

    p = _load_params(args.config)
    tp = trim(args.lift_ref, args.alpha, p)
    if args.json:
        print(json.dumps({"theta": tp.theta, "P": tp.P, "F_l": tp.F_l, "alpha": tp.alpha}))
    else:
        print(
            f"trim of {p.name!r} for F_l = {tp.F_l:g} N at alpha = {tp.alpha:g} rad "
            f"({math.degrees(tp.alpha):.3f} deg):"
        )
        print(f"  theta = {tp.theta:.6f} rad ({math.degrees(tp.theta):.3f} deg)")
        print(f"  P     = {tp.P:.1f} Pa")
    return 0


def _build_parser() -> _Parser:
    parser = _Parser(
        prog="wingctl",
        description="Gust estimation and rejection for "
        "proprioceptive soft morphing wings (python-control).",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("trim", help="steady curvature and pressure for a lift reference")
    p.add_argument(
        "--lift-ref",
        type=_finite("--lift-ref"),
        required=True,
        metavar="N",
        help="lift reference, N",
    )
    p.add_argument(
        "--alpha",
        type=_finite("--alpha"),
        default=0.0,
        metavar="RAD",
        help="angle of attack, rad (default 0)",
    )
    p.add_argument("--config", metavar="FILE", help="wing configuration (TOML)")
    p.add_argument("--json", action="store_true", help="print JSON {theta, P, F_l, alpha}")
    p.set_defaults(func=_cmd_trim)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = _build_parser()
    try:
        args = parser.parse_args(argv)
        return int(args.func(args))
    except _UsageError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    except (ValueError, OSError, SimulationError) as exc:
        # ParameterError, UnreachableLiftError, CSVFormatError, SimulationError ...
        msg = " ".join(str(exc).split())
        print(f"wingctl: error: {msg}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
