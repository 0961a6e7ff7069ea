"""Parser, error handling and the command registry of ``wingctl``."""

from __future__ import annotations

import argparse
import importlib
import math
import sys
from collections.abc import Callable, Sequence

from ..errors import WingctlError
from ..params import WingParams

__all__ = ["COMMANDS", "Parser", "finite", "load_params", "main"]

#: Command modules, in the order ``wingctl --help`` lists them.
COMMANDS = ("trim", "simulate", "reproduce", "montecarlo")


class UsageError(Exception):
    """A command-line usage error (reported on one line, exit status 2)."""


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and exit status 2."""

    def error(self, message: str):  # type: ignore[override]
        raise UsageError(f"{self.prog}: {message}")


def finite(kind: str, positive: bool = False) -> Callable[[str], float]:
    """argparse type: a finite float (optionally > 0) named ``kind`` in errors."""

    def conv(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{kind} must be a number, got {text!r}") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{kind} must be finite, got {text!r}")
        if positive and v <= 0:
            raise argparse.ArgumentTypeError(f"{kind} must be > 0, got {text!r}")
        return v

    return conv


def load_params(path: str | None) -> WingParams:
    """The wing of ``--config`` (TOML), or the paper's."""
    return WingParams() if path is None else WingParams.from_toml(path)


def build_parser() -> Parser:
    parser = Parser(
        prog="wingctl",
        description="Gust estimation and rejection for "
        "proprioceptive soft morphing wings (python-control).",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for name in COMMANDS:
        importlib.import_module(f".{name}", __package__).register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        return int(args.func(args))
    except UsageError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    except (WingctlError, ValueError, OSError) as exc:
        # every wingctl error (bad parameter, unreachable reference, malformed file,
        # solver failure ...) and bad values reported by numpy/scipy-level checks
        msg = " ".join(str(exc).split())
        print(f"wingctl: error: {msg}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
