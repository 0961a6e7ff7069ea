"""Compiling an exported controller with the system's C compiler (tests, benchmarks).

The exported code needs only a C99 compiler and libm; this module finds one
(``$CC``, else ``cc``, ``gcc``, ``clang`` on the PATH) and builds the demo or
the benchmark with the strict flags the tests hold the code to.
"""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
from collections.abc import Sequence
from pathlib import Path

__all__ = ["STRICT", "CompileError", "c_compiler", "compile_program"]

#: The warnings the exported code compiles without (warnings are errors).
STRICT = ("-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror")


class CompileError(RuntimeError):
    """The C compiler refused the exported code (its message included)."""


def c_compiler() -> list[str] | None:
    """The C compiler command: ``$CC`` (split as a shell would), else the first of cc,
    gcc, clang on the PATH; None if there is none."""
    env = os.environ.get("CC", "").strip()
    if env:
        cmd = shlex.split(env)
        return cmd if shutil.which(cmd[0]) else None
    for name in ("cc", "gcc", "clang"):
        path = shutil.which(name)
        if path:
            return [path]
    return None


def compile_program(
    directory: str | Path,
    program: str,
    *,
    prefix: str = "wingctl_ctrl",
    opt: str = "-O2",
    flags: Sequence[str] = STRICT,
    timeout: float = 300.0,
) -> Path:
    """Compile ``<prefix>_<program>.c`` with the controller into ``<prefix>_<program>``.

    Parameters
    ----------
    directory : str or Path
        An exported directory (:func:`wingctl.export.export_c`).
    program : {"demo", "bench"}
        Which program.
    prefix : str
        The export's prefix.
    opt : str
        Optimisation flag.
    flags : sequence of str
        Further compiler flags (default :data:`STRICT`).
    timeout : float
        Seconds before the compiler is stopped.

    Returns
    -------
    Path
        The executable.

    Raises
    ------
    FileNotFoundError
        No C compiler (:func:`c_compiler`).
    CompileError
        The compiler failed; its output is in the message.
    """
    cc = c_compiler()
    if cc is None:
        raise FileNotFoundError("no C compiler: set CC or install cc, gcc or clang")
    d = Path(directory)
    exe = d / f"{prefix}_{program}"
    sources = [d / f"{prefix}_{program}.c", d / f"{prefix}.c", d / f"{prefix}_casadi.c"]
    cmd = [*cc, *flags, opt, "-o", str(exe), *map(str, sources), "-lm"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0:
        raise CompileError(f"{shlex.join(cmd)} failed:\n{r.stdout}{r.stderr}")
    return exe
