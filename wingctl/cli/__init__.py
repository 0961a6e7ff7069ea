"""The ``wingctl`` command line: one module per command.

Each command module defines ``register(subparsers)``, which adds its
sub-parser and sets ``func`` to a function ``(args) -> exit status``.  Every
bad input (an unreachable reference, a malformed file, a parameter out of
range) ends with exit status 2 and one line on stderr, never a traceback.
"""

from ._main import main

__all__ = ["main"]
