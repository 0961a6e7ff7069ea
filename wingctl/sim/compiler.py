"""C compilation of CasADi functions, cached on disk by the hash of the generated source.

The simulation engine generates C for its integration functions with CasADi's
code generator and compiles them with the system C compiler into shared
libraries, loaded back with ``casadi.external``.  The functions are split into as
many libraries as the machine has cores, compiled in parallel: each library holds
several functions, which share one copy of CasADi's integrator runtime in it (it
is most of the source), so two libraries of two integrators compile in 2.2 s
where four of one took 3.2 s on two cores (benchmarks/run.py, P6).  Hand-written C
(:class:`CUnit`, e.g. RODAS4's integrator) is a file of its own, compiled at the same
time as the generated functions it calls and linked with them into one library: the
integrator's file took longer to compile than the functions'.  A library is
named after the SHA-256 of its source, the compiler flags, the processor and the
CasADi version, so an unchanged loop is compiled once per machine; a changed block
gives new source and a new library.  Libraries are written to a temporary name and
renamed, so concurrent processes (Monte Carlo workers) never load a half-written file.

Where no C compiler is found (or ``WINGCTL_NO_COMPILE=1``), the functions run
in CasADi's virtual machine instead: the same numbers, several times slower.

The cache lives in ``$WINGCTL_CACHE``, else ``$XDG_CACHE_HOME/wingctl``, else
``~/.cache/wingctl``.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import platform
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import casadi as ca

__all__ = ["FLAGS", "NATIVE", "CUnit", "cache_dir", "compile_functions", "compiler"]

#: Compiler flags: -O2 halves the run time of -O1 for twice its compile time (measured on
#: the closed loop: 1.6 s against 0.9 s to compile, see benchmarks/run.py); -O3 takes 5 %
#: off the integration of -O2 (the paper's gusts, 7.6 against 8.0 ms a run) for the same
#: compile time and the same numbers: neither reorders floating-point arithmetic.
FLAGS = ("-O3", "-fPIC", "-shared")

#: Added where the compiler accepts them: code for this machine's instruction set (10 %
#: less integration time on the paper's gusts, benchmarks/run.py), without fused
#: multiply-adds, so the results are bit for bit those of plain -O2 (FMA contraction moved
#: the gust run's outputs by up to 2e-6, at the solver tolerance).  Libraries built so are
#: keyed by the processor (:func:`_processor`) as well.
NATIVE = ("-march=native", "-ffp-contract=off")


def cache_dir() -> Path:
    """Directory of the compiled libraries (created on first use)."""
    env = os.environ.get("WINGCTL_CACHE")
    if env:
        base = Path(env)
    else:
        xdg = os.environ.get("XDG_CACHE_HOME")
        base = (Path(xdg) if xdg else Path.home() / ".cache") / "wingctl"
    base.mkdir(parents=True, exist_ok=True)
    return base


def compiler() -> str | None:
    """The C compiler to use (``$CC``, else ``cc``), or None when there is none."""
    if os.environ.get("WINGCTL_NO_COMPILE"):
        return None
    return shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")


#: /proc/cpuinfo fields that identify an instruction set (x86 and ARM names).
_CPU_KEYS = ("vendor_id", "model name", "flags", "Features", "CPU part")


@lru_cache(maxsize=1)
def _processor() -> str:
    """The processor's model and instruction-set flags (a library built with
    :data:`NATIVE` runs only where they match: a shared home directory may serve several
    machines)."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return f"{platform.machine()} {platform.processor()}"
    keep = [ln for ln in text.splitlines()[:40] if ln.split(":")[0].strip() in _CPU_KEYS]
    return "\n".join(keep) or f"{platform.machine()} {platform.processor()}"


@dataclass(frozen=True)
class CUnit:
    """A library of its own: CasADi functions generated as C, followed by hand-written C
    (``code``) that calls them and exports the functions ``exports`` with CasADi's
    external-function interface, and plain C functions ``symbols`` loaded with ``ctypes``
    (e.g. :mod:`.rodas`'s integrator, whose arrays have the run's sizes)."""

    functions: tuple[ca.Function, ...]
    code: str
    exports: tuple[str, ...]
    symbols: tuple[str, ...] = ()


#: Put before every generated source: C99's fmax and fmin inline.  GCC calls libm's for
#: them (their NaN rule has no x86 instruction), and the calls in the right-hand side
#: took a third of RODAS4's integration time on the paper's gusts.  The values are those
#: of CasADi's virtual machine bit for bit: the larger (smaller) argument, the first of
#: two equal ones, the other one where one is NaN.  (Libm's differ at most in the sign
#: of a zero from two equal zeros; the paper's scenarios give the same bits with both.)
PROLOGUE = """#include <math.h>
static inline double wg_fmax(double a, double b) { return (a >= b || b != b) ? a : b; }
static inline double wg_fmin(double a, double b) { return (a <= b || b != b) ? a : b; }
#define fmax wg_fmax
#define fmin wg_fmin
"""


#: What hand-written C compiled apart from the CasADi functions it calls needs of the
#: generated file: its number types and export attribute (CasADi's own definitions).
_DECLARATIONS = """#ifndef casadi_real
#define casadi_real double
#endif
#ifndef casadi_int
#define casadi_int long long int
#endif
#ifndef CASADI_SYMBOL_EXPORT
#if defined(__GNUC__) && defined(GCC_HASCLASSVISIBILITY)
#define CASADI_SYMBOL_EXPORT __attribute__((visibility("default")))
#else
#define CASADI_SYMBOL_EXPORT
#endif
#endif
"""


def _source(functions: Sequence[ca.Function], name: str, code: str = "") -> str:
    cg = ca.CodeGenerator(f"{name}.c", {"with_header": False})
    for f in functions:
        cg.add(f)
    with tempfile.TemporaryDirectory() as d:
        cg.generate(d + os.sep)
        return PROLOGUE + (Path(d) / f"{name}.c").read_text() + code


def _sources(functions: Sequence[ca.Function], name: str, code: str) -> list[str]:
    """The C files of one library: the generated functions, and the hand-written code (if
    any) as a file of its own, with the functions' prototypes.  Two files compile in
    parallel: RODAS4's integrator took longer to compile than the generated functions it
    calls (which it calls through the library's symbol table either way)."""
    if not code:
        return [_source(functions, name)]
    protos = "".join(
        f"int {f.name()}(const casadi_real** arg, casadi_real** res, casadi_int* iw, "
        "casadi_real* w, int mem);\n"
        for f in functions
    )
    return [_source(functions, name), PROLOGUE + _DECLARATIONS + protos + code]


class _Build:
    """One library being compiled: each C file to an object (all at once, in parallel
    with the other libraries' files), then linked; a single file is compiled and linked
    in one step."""

    def __init__(self, cc: str, files: list[Path], out: Path, lib: Path) -> None:
        self.cc, self.files, self.out, self.lib = cc, files, out, lib
        self.objs = [f.with_suffix(".o") for f in files] if len(files) > 1 else []
        self.procs = [_start(self._command(i, native=True)) for i in range(len(files))]

    def _command(self, i: int, native: bool) -> list[str]:
        flags = [*FLAGS, *NATIVE] if native else list(FLAGS)
        if not self.objs:
            return [self.cc, *flags, str(self.files[0]), "-o", str(self.out), "-lm"]
        flags = [f for f in flags if f != "-shared"]
        return [self.cc, *flags, "-c", str(self.files[i]), "-o", str(self.objs[i])]

    def finish(self) -> None:
        """Wait for the compiler (again with the plain flags where it refused
        :data:`NATIVE`), link, and move the library into the cache."""
        for i, proc in enumerate(self.procs):
            _, err = proc.communicate()
            if proc.returncode != 0:  # a compiler without -march=native: the plain flags
                proc = _start(self._command(i, native=False))
                _, err = proc.communicate()
            if proc.returncode != 0:
                raise RuntimeError(f"the C compiler failed on {self.files[i].name}: {err[-2000:]}")
        if self.objs:
            link = _start([self.cc, "-shared", *map(str, self.objs), "-o", str(self.out), "-lm"])
            _, err = link.communicate()
            if link.returncode != 0:
                raise RuntimeError(f"the linker failed on {self.out.name}: {err[-2000:]}")
        os.replace(self.out, self.lib)


def _partition(n: int, parts: int) -> list[list[int]]:
    """Indices 0..n-1 dealt round-robin into at most ``parts`` groups (the engine lists its
    integrators, alike in size, before the small output function)."""
    k = max(1, min(parts, n))
    return [list(range(i, n, k)) for i in range(k)]


def _start(cmd: list[str]) -> subprocess.Popen:
    return subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)


def compile_functions(
    functions: Sequence[ca.Function], name: str = "wingctl", units: Sequence[CUnit] = ()
) -> tuple[list[ca.Function], bool]:
    """The functions compiled to C (cached), or the originals when no compiler exists.

    The functions are shared out among one library per core (module notes), each unit
    is a library of its own, and the missing libraries are compiled in parallel, so a
    cold start costs the longest compile, not their sum.

    Parameters
    ----------
    functions : sequence of casadi.Function
        Functions with distinct names.
    name : str
        Stem of the generated files.
    units : sequence of CUnit
        Hand-written C with the functions it calls (compiled only: without a compiler
        they are not returned).

    Returns
    -------
    (list of casadi.Function, bool)
        The loaded functions in the same order, then each unit's exports and its
        symbols (``ctypes`` functions, without argument types), and whether they are
        compiled (without a compiler: ``functions`` alone, False).

    Raises
    ------
    RuntimeError
        If the compiler fails on the generated source (a bug: the message has the
        compiler's output).
    """
    cc = compiler()
    if cc is None:
        return list(functions), False
    groups = _partition(len(functions), os.cpu_count() or 1) if functions else []
    plans = [([functions[i] for i in group], "", None) for group in groups]
    plans += [(list(u.functions), u.code, u.exports + u.symbols) for u in units]
    libs, jobs = [], []
    with tempfile.TemporaryDirectory(dir=cache_dir()) as d:
        for members, code, exports in plans:
            names = exports if exports is not None else [f.name() for f in members]
            stem = f"{name}_{'_'.join(names)}"[:120]
            srcs = _sources(members, stem, code)
            key = hashlib.sha256(
                "\n".join([*srcs, cc, *FLAGS, *NATIVE, _processor(), ca.__version__]).encode()
            ).hexdigest()[:24]
            lib = cache_dir() / f"{stem}_{key}.so"
            libs.append(lib)
            if lib.exists():
                continue
            names = [lib.stem] if len(srcs) == 1 else [f"{lib.stem}_{i}" for i in range(len(srcs))]
            files = [Path(d) / f"{n}.c" for n in names]
            for f, src in zip(files, srcs, strict=True):
                f.write_text(src)
            jobs.append(_Build(cc, files, Path(d) / lib.name, lib))
        for job in jobs:
            job.finish()
    loaded: list[ca.Function | None] = [None] * len(functions)
    for group, lib in zip(groups, libs[: len(groups)], strict=True):
        for i in group:
            loaded[i] = ca.external(functions[i].name(), str(lib))
    for u, lib in zip(units, libs[len(groups) :], strict=True):
        loaded += [ca.external(e, str(lib)) for e in u.exports]
        if u.symbols:
            so = ctypes.CDLL(str(lib))
            loaded += [getattr(so, sym) for sym in u.symbols]
    return loaded, True
