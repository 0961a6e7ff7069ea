"""C99 source of one CasADi Function, namespaced and warning-free.

:func:`generate` runs ``casadi.CodeGenerator`` on a step Function (the
controller's one symbolic definition) and returns the ``.c`` and ``.h`` text
ready to be compiled with ``-std=c99 -Wall -Wextra -pedantic -Werror`` and
linked with libm only:

- the Function is renamed ``<prefix>_casadi``, so its entry points are
  ``<prefix>_casadi``, ``<prefix>_casadi_work`` ...; the generator's option
  ``prefix`` namespaces its helpers (``casadi_sq``, the sparsity patterns) as
  ``<prefix>_casadi_...``, so two exported controllers link into one program;
- ``casadi_real`` is ``double`` or ``float`` (``float32``); the generated code
  keeps its constants as double literals, which C converts on assignment;
- the work array ``w`` the caller passes (the vectors of the MX step: the RK4
  substep's carries) lives in the controller's state struct, static memory the
  linker accounts for; the scalar intermediates of each SX function are locals
  (CasADi's default, not ``avoid_stack``): with the prediction folded, the
  largest frame is the substep's, under 1 kB at -O2, and locals are faster and
  smaller code than the work array (docs/export.md);
- in float, every C99 math function is called in its float version (``sinf``,
  ``fabsf``, ``fminf`` ... :func:`float_math`): CasADi writes the double ones,
  which on a microcontroller with a single-precision FPU are emulated in software;
- CasADi's generated functions take arguments they may not use (``iw``, ``w``,
  ``mem``), which ``-Wextra`` flags: each unused parameter gets a ``(void)``
  cast (:func:`silence_unused`), the only change made to CasADi's text.

CasADi's codegen is documented in its user guide, section "Generating C code"
(https://web.casadi.org/docs/#generating-c-code).
"""

from __future__ import annotations

import re
import tempfile
from dataclasses import dataclass
from pathlib import Path

import casadi as ca

__all__ = ["GeneratedCode", "check_prefix", "float_math", "generate", "silence_unused"]

#: The C99 <math.h> functions that have a float version named with an ``f`` suffix.
_MATH = (
    "acos asin atan atan2 cbrt ceil copysign cos cosh erf erfc exp exp2 expm1 fabs floor "
    "fmax fmin fmod hypot log log10 log1p log2 pow round sin sinh sqrt tan tanh trunc"
).split()
_MATH_CALL = re.compile(r"(?<![\w.])(" + "|".join(_MATH) + r")\s*\(")

#: A C identifier short enough for every compiler's external-name limit (C99: 31).
_PREFIX = re.compile(r"^[A-Za-z_][A-Za-z0-9_]{0,19}$")

#: A function definition's first line in CasADi's output: return type, name, parameters, ``{``.
_DEFINITION = re.compile(
    r"^(?P<head>(?:static\s+)?[A-Za-z_][\w\s\*]*?\b[A-Za-z_]\w*\s*\((?P<params>[^;{}()]*)\)\s*)"
    r"\{(?P<rest>.*)$"
)


@dataclass(frozen=True)
class GeneratedCode:
    """The generated C of one Function.

    Attributes
    ----------
    name : str
        The C entry point (``<prefix>_casadi``); files ``name + ".c"`` and ``".h"``.
    source, header : str
        The text of the ``.c`` and ``.h`` files.
    sizes : dict
        ``sz_arg``, ``sz_res``, ``sz_iw``, ``sz_w``: the work array sizes the
        caller provides (CasADi's ``Function.sz_*``).
    real : str
        ``"double"`` or ``"float"``.
    """

    name: str
    source: str
    header: str
    sizes: dict
    real: str


def check_prefix(prefix: str) -> str:
    """``prefix`` if it is a C identifier of 1-20 characters, else ``ValueError``."""
    if not isinstance(prefix, str) or not _PREFIX.match(prefix):
        raise ValueError(
            f"prefix = {prefix!r} must be a C identifier of 1 to 20 characters "
            "(letters, digits, underscores; not starting with a digit)"
        )
    return prefix


def _param_names(params: str) -> list[str]:
    names = []
    for part in params.split(","):
        part = part.strip()
        if not part or part == "void":
            continue
        m = re.search(r"([A-Za-z_]\w*)\s*(\[[^\]]*\])?$", part)
        if m:
            names.append(m.group(1))
    return names


def silence_unused(source: str) -> str:
    """Add ``(void)name;`` to each function definition of ``source`` that ignores ``name``.

    Works on CasADi's layout: a definition starts on one line ending with ``{``
    (or holds the whole body on that line) and ends at the next line that is
    exactly ``}``.

    Examples
    --------
    >>> print(silence_unused("int f(int a, int b) {\\n  return a;\\n}\\n"), end="")
    int f(int a, int b) { (void)b;
      return a;
    }
    >>> silence_unused("int g(void) { return 1;}")
    'int g(void) { return 1;}'
    """
    lines = source.split("\n")
    out = []
    i = 0
    while i < len(lines):
        line = lines[i]
        m = _DEFINITION.match(line)
        if m is None or line.startswith((" ", "\t", "#")):
            out.append(line)
            i += 1
            continue
        if m.group("rest").rstrip().endswith("}"):  # one-line body
            body, j = m.group("rest"), i
        else:
            j = i + 1
            while j < len(lines) and lines[j] != "}":
                j += 1
            body = m.group("rest") + "\n" + "\n".join(lines[i + 1 : j])
        unused = [n for n in _param_names(m.group("params")) if not re.search(rf"\b{n}\b", body)]
        casts = "".join(f" (void){n};" for n in unused)
        out.append(f"{m.group('head')}{{{casts}{m.group('rest')}")
        i += 1
    return "\n".join(out)


def float_math(source: str) -> str:
    """``source`` with every call of a C99 math function replaced by its float version.

    >>> float_math("y = sqrt(x) + casadi_fabs(fabs(x));")
    'y = sqrtf(x) + casadi_fabs(fabsf(x));'
    """
    return _MATH_CALL.sub(lambda m: m.group(1) + "f(", source)


def generate(step: ca.Function, prefix: str, *, float32: bool = False) -> GeneratedCode:
    """C99 source of ``step``, renamed ``<prefix>_casadi`` (see the module notes).

    Parameters
    ----------
    step : casadi.Function
        The function to generate (any dense inputs and outputs).
    prefix : str
        Namespace of every external symbol (:func:`check_prefix`).
    float32 : bool
        ``casadi_real`` is ``float`` (else ``double``).

    Returns
    -------
    GeneratedCode
    """
    if not isinstance(step, ca.Function):
        raise TypeError(f"step must be a casadi.Function, got {type(step).__name__}")
    name = f"{check_prefix(prefix)}_casadi"
    renamed = _renamed(step, name)
    real = "float" if float32 else "double"
    opts = {
        "with_header": True,
        # scalar intermediates in locals: with the RK4 substep folded (written once) the
        # largest stack frame is under 1 kB, and the code is faster and smaller than with
        # them in the work array (avoid_stack, needed when the substeps were unrolled:
        # GCC gave that a 28 kB frame); docs/export.md has the measurements
        "avoid_stack": False,
        "casadi_real": real,
        "casadi_int": "int",
        "prefix": f"{name}_",
        "with_export": False,
        "main": False,
        "mex": False,
        "cpp": False,
        "verbose": False,
    }
    with tempfile.TemporaryDirectory(prefix="wingctl-codegen-") as d:
        cg = ca.CodeGenerator(name, opts)
        cg.add(renamed)
        cg.generate(d + "/")
        source = (Path(d) / f"{name}.c").read_text()
        header = (Path(d) / f"{name}.h").read_text()
    sizes = {
        "sz_arg": int(renamed.sz_arg()),
        "sz_res": int(renamed.sz_res()),
        "sz_iw": int(renamed.sz_iw()),
        "sz_w": int(renamed.sz_w()),
    }
    source = silence_unused(source)
    if float32:
        source = float_math(source)
    return GeneratedCode(
        name=name,
        source=source.rstrip("\n") + "\n",
        header=header.rstrip("\n") + "\n",
        sizes=sizes,
        real=real,
    )


def _renamed(fn: ca.Function, name: str) -> ca.Function:
    """``fn`` under another name: the same expression graph (SX stays SX)."""
    ins = fn.sx_in() if fn.is_a("SXFunction") else fn.mx_in()
    return ca.Function(name, ins, fn.call(ins), fn.name_in(), fn.name_out())
