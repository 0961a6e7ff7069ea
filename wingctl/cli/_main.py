"""Parser, error handling and the command registry of ``wingctl``.

Exit status and stderr, for every command:

- 0: success.  Warnings (a lift reference the wing cannot reach, so the
  pressure saturates; a guarded covariance) are printed as one line each,
  ``wingctl: warning: ...``, and do not change the status.
- 2: bad input (a usage error, a value out of range, an unreachable trim, a
  malformed CSV or TOML file, a file that cannot be read or written, a
  failed simulation): exactly one line, ``wingctl: error: ...``.
- 3: ``wingctl tune`` found no design meeting the spec: a result, not an
  error (the binding constraint is printed, the front and figure written).
- 1: an internal error (a bug): one line naming the exception; set the
  environment variable ``WINGCTL_DEBUG=1`` to get the traceback instead.
- 130: interrupted (Ctrl-C), one line, within about half a second whatever
  the command computes (it runs in a child process, :mod:`.isolate`), and no
  output file is left half-written.

Every numeric option has a unit, a valid range and a default defined once
(:mod:`.options`) and checked while the command line is parsed, before any
work; ``--help`` of each command prints them.

Output files, one policy for every command (:mod:`.outputs`), checked
before any work:

- an output is never one of the command's input files (``--config``,
  ``simulate --alpha``), even with ``--force``;
- an existing output is replaced only with ``--force`` (``simulate -o``,
  ``montecarlo -o``, ``report -o``/``--png``, ``config --write``); an output
  directory (``export --c DIR``) only if it is empty, unless ``--force``;
- its folder must exist and be writable (only the report's default folder,
  ``reports/out``, is created);
- outputs are written to a temporary file beside the target and renamed
  when complete (:mod:`wingctl.files`): an error or Ctrl-C leaves the
  previous file, if any, untouched.
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import re
import sys
import warnings
from collections.abc import Callable, Sequence

from ..errors import WingctlError, WingctlWarning
from ..params import WingParams
from .isolate import can_isolate, run_isolated
from .options import CHOICES, add_choice, add_numeric
from .outputs import add_input, check_paths, output_paths

__all__ = [
    "COMMANDS",
    "Parser",
    "add_alpha",
    "add_config",
    "add_hydro",
    "add_lift_ref",
    "finite",
    "load_params",
    "main",
]

#: Command modules, in the order ``wingctl --help`` lists them.
COMMANDS = (
    "trim",
    "simulate",
    "reproduce",
    "analyse",
    "montecarlo",
    "report",
    "config",
    "calibrate",
    "tune",
    "export",
)


class UsageError(Exception):
    """A command-line usage error (reported on one line, exit status 2)."""


#: What a negative *number* looks like on the command line, so that ``--alpha -1e-3``
#: or ``--alpha -inf`` is a value, not an unknown option (argparse's own pattern
#: misses exponents and inf/nan).
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.I)


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and exit status 2.

    Options must be spelt out (no abbreviations: ``--lift`` is not silently
    ``--lift-ref``), and negative numbers in any notation are values.
    """

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str):  # type: ignore[override]
        # "argument --alpha: --alpha = 5.0 rad is outside ...": say the option once
        m = re.match(r"argument (\S+): (.*)$", message, re.S)
        if m and any(m.group(2).startswith(f) for f in m.group(1).split("/")):
            message = m.group(2)
        command = self.prog.removeprefix("wingctl").strip()
        raise UsageError(f"wingctl: error: {command + ': ' if command else ''}{message}")


def finite(kind: str, positive: bool = False) -> Callable[[str], float]:
    """argparse type: a finite float (optionally > 0) named ``kind`` in errors.

    Kept for options not yet in :data:`wingctl.cli.options.OPTIONS`; a numeric
    option belongs there (``add_numeric``), where its range, unit and default
    are defined once (a test lists every typed option that is not).
    """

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


def add_lift_ref(p: argparse.ArgumentParser, required: bool = False) -> None:
    """``--lift-ref N``: the lift reference, N (default: the configuration's F_ref)."""
    add_numeric(p, "--lift-ref", required=required, default_text="the configuration's F_ref")


def add_alpha(p: argparse.ArgumentParser, default_text: str | None = None) -> None:
    """``--alpha RAD``: the angle of attack of an operating point, rad (default 0)."""
    if default_text is None:
        add_numeric(p, "--alpha", default=0.0)
    else:
        add_numeric(p, "--alpha", default_text=default_text)


def add_config(p: argparse.ArgumentParser, help: str = "wing configuration, TOML") -> None:
    """``--config FILE``: a wing configuration (TOML, see ``wingctl config --write``)."""
    p.add_argument("--config", metavar="FILE", help=help + " (default: the paper's wing)")
    add_input(p, "config", "--config")


def add_hydro(p: argparse.ArgumentParser) -> None:
    """``--hydro {quasi-steady,unsteady}``: the wing's hydrodynamics (default: the
    configuration's ``hydro``), from :data:`wingctl.cli.options.CHOICES`."""
    add_choice(p, "--hydro")


def load_params(path: str | None, args: argparse.Namespace | None = None) -> WingParams:
    """The wing of ``--config`` (TOML), or the paper's, with the choice options of ``args``
    (``--hydro``) applied."""
    params = WingParams() if path is None else WingParams.from_toml(path)
    changes = {
        opt.field: getattr(args, opt.field)
        for opt in CHOICES.values()
        if args is not None and getattr(args, opt.field, None) is not None
    }
    return params.replace(**changes) if changes else params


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


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """warnings.showwarning for the command line: one line, no source echo."""
    kind = "warning" if issubclass(category, WingctlWarning) else category.__name__
    print(f"wingctl: {kind}: {_one_line(message)}", file=sys.stderr)


def _os_message(exc: OSError) -> str:
    if exc.filename is not None and exc.strerror:
        return f"{exc.filename}: {exc.strerror}"
    return str(exc)


def _interrupted(exc: BaseException) -> bool:
    """Whether Ctrl-C caused exc: a KeyboardInterrupt, or one raised while a C extension
    (CasADi's integrator) was returning, which Python reports as a SystemError "returned
    a result with an exception set" chained to it."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


def _report(exc: BaseException, quiet_interrupt: bool = False) -> int:
    """Print the one line of a failed command and return its exit status (see the notes)."""
    if _interrupted(exc):
        if not quiet_interrupt:
            print("wingctl: interrupted", file=sys.stderr)
        return 130
    if isinstance(exc, UsageError):
        print(_one_line(exc), file=sys.stderr)
        return 2
    if isinstance(exc, BrokenPipeError):
        # the reader went away (e.g. `wingctl analyse --json | head`): not an error;
        # point stdout at devnull so the interpreter's final flush stays quiet
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    if isinstance(exc, OSError):
        print(f"wingctl: error: {_one_line(_os_message(exc))}", file=sys.stderr)
        return 2
    if isinstance(exc, WingctlError | ValueError):
        # every wingctl error (bad parameter, unreachable reference, malformed file,
        # solver failure ...) and bad values reported by numpy/scipy-level checks
        print(f"wingctl: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    if isinstance(exc, KeyboardInterrupt):
        if not quiet_interrupt:
            print("wingctl: interrupted", file=sys.stderr)
        return 130
    if not isinstance(exc, Exception) or os.environ.get("WINGCTL_DEBUG"):
        raise exc
    print(
        f"wingctl: internal error: {type(exc).__name__}: {_one_line(exc)} "
        "(a bug; please report it; WINGCTL_DEBUG=1 shows the traceback)",
        file=sys.stderr,
    )
    return 1


def _run(args: argparse.Namespace, quiet_interrupt: bool = False) -> int:
    try:
        status = int(args.func(args))
        sys.stdout.flush()  # a closed pipe shows here, inside the error handling
        return status
    except SystemExit:
        raise
    except BaseException as exc:
        return _report(exc, quiet_interrupt)


def main(argv: Sequence[str] | None = None, *, isolate: bool | None = None) -> int:
    """Run the command line; returns the exit status (see the module notes).

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments (default ``sys.argv[1:]``).
    isolate : bool, optional
        Run the command in a child process, so that Ctrl-C stops it at once
        (:mod:`wingctl.cli.isolate`).  Default: when run as the program (no
        ``argv``, the process's own stdout and stderr, POSIX).
    """
    with warnings.catch_warnings():
        warnings.simplefilter("always", WingctlWarning)
        warnings.showwarning = _show_warning
        try:
            args = build_parser().parse_args(argv)
            check_paths(args)
        except SystemExit:
            raise
        except BaseException as exc:
            return _report(exc)
        if isolate is None:
            isolate = (
                argv is None
                and can_isolate()
                and sys.stdout is sys.__stdout__
                and sys.stderr is sys.__stderr__
            )
        if not isolate:
            return _run(args)
        outputs = list(output_paths(args))
        return run_isolated(lambda: _run(args, quiet_interrupt=True), lambda pid: outputs)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
