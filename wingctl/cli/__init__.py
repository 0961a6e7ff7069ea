"""The ``wingctl`` command line: one module per command.

Each command module defines ``register(subparsers)``, which adds its
sub-parser and sets ``func`` to a function ``(args) -> exit status``.  Every
bad input (an unreachable reference, a malformed file, a parameter out of
range) ends with exit status 2 and one line on stderr, never a traceback.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

__all__ = ["main"]


def main(argv: Sequence[str] | None = None, *, isolate: bool | None = None) -> int:
    """Run the command line; returns the exit status (see :func:`wingctl.cli._main.main`).

    The command modules are imported here, inside the handling of Ctrl-C: an
    interrupt while they load (the first few tenths of a second) ends with
    status 130 and ``wingctl: interrupted``, like one at any later time.
    """
    try:
        from ._main import main as run
    except KeyboardInterrupt:
        print("wingctl: interrupted", file=sys.stderr)
        return 130
    return run(argv, isolate=isolate)
