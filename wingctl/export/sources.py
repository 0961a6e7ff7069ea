"""The text of every exported file: the generated step plus the hand-written C around it.

The hand-written files are templates in ``wingctl/export/templates`` (plain
C with ``@NAME@`` placeholders, readable and compilable by eye);
:func:`render` fills them for one controller.  Nothing here touches the
disk; :mod:`wingctl.export.write` does.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources

import casadi as ca
import numpy as np

from .codegen import GeneratedCode, check_prefix, generate

__all__ = ["INPUTS", "OUTPUTS", "Provenance", "check_step", "render"]

#: The step Function's inputs and outputs, by name and in order.
INPUTS = ("x", "theta_meas", "P_meas", "F_ref")
OUTPUTS = ("x_next", "P_cmd", "alpha_hat")

#: Template -> exported file name (``{p}`` is the prefix).
_FILES = {
    "ctrl.h.in": "{p}.h",
    "ctrl.c.in": "{p}.c",
    "demo.c.in": "{p}_demo.c",
    "bench.c.in": "{p}_bench.c",
    "Makefile.in": "Makefile",
    "README.txt.in": "README.txt",
}

#: The time per step measured by benchmarks/export_step.py on wingctl's development
#: machine, quoted in every README.txt (docs/export.md has the measurement).
MEASURED = (
    "For reference, wingctl's benchmarks/export_step.py measured the paper's design at\n"
    "100 Hz (25 RK4 substeps per period) at 7.0 us per step in double and 13 us in float\n"
    "(cc -O2, GCC 12, an x86-64 AMD EPYC core; float is slower there, docs/export.md),\n"
    "against 250 us for the same step Function called from Python."
)


@dataclass(frozen=True)
class Provenance:
    """What the exported header says the code was generated from.

    Attributes
    ----------
    config : str
        The configuration's name.
    config_sha256 : str
        :func:`wingctl.provenance.config_sha256` of the configuration.
    wingctl_version : str
        The generating wingctl's version.
    P_min, P_max : float
        The command's saturation limits, Pa (documented in the header).
    """

    config: str = "unknown configuration"
    config_sha256: str = "unknown"
    wingctl_version: str = ""
    P_min: float = math.nan
    P_max: float = math.nan

    @classmethod
    def of(cls, params) -> Provenance:
        """The provenance of a :class:`~wingctl.params.WingParams`."""
        from ..provenance import config_sha256, wingctl_version

        return cls(
            config=params.name,
            config_sha256=config_sha256(params),
            wingctl_version=wingctl_version(),
            P_min=float(params.P_min),
            P_max=float(params.P_max),
        )


def check_step(step: ca.Function, x0) -> np.ndarray:
    """Check that ``step`` is a controller step and ``x0`` its state; return x0 as floats.

    Raises
    ------
    TypeError
        ``step`` is not a ``casadi.Function``.
    ValueError
        Its inputs are not ``(x, theta_meas, P_meas, F_ref)`` or its outputs not
        ``(x_next, P_cmd, alpha_hat)`` (x and x_next dense columns of one size, the
        rest scalars), or ``x0`` is not a finite vector of that size.
    """
    if not isinstance(step, ca.Function):
        raise TypeError(f"step must be a casadi.Function, got {type(step).__name__}")
    got = (tuple(step.name_in()), tuple(step.name_out()))
    if got != (INPUTS, OUTPUTS):
        raise ValueError(f"step must map {INPUTS} to {OUTPUTS}; got {got[0]} -> {got[1]}")
    nx = step.size1_in(0)
    for i, name in enumerate(INPUTS):
        want = (nx, 1) if i == 0 else (1, 1)
        if step.size_in(i) != want or not step.sparsity_in(i).is_dense():
            raise ValueError(f"step input {name} must be dense {want}, got {step.size_in(i)}")
    for i, name in enumerate(OUTPUTS):
        want = (nx, 1) if i == 0 else (1, 1)
        if step.size_out(i) != want or not step.sparsity_out(i).is_dense():
            raise ValueError(f"step output {name} must be dense {want}, got {step.size_out(i)}")
    x = np.asarray(x0, dtype=float).ravel()
    if x.shape != (nx,) or not np.all(np.isfinite(x)):
        raise ValueError(f"x0 must be {nx} finite values (the step's state), got {x0!r}")
    return x


def _g(v: float) -> str:
    """A C double literal that reads back as v."""
    text = repr(float(v))
    return text if any(c in text for c in ".en") else text + ".0"


def render(
    step: ca.Function,
    x0,
    *,
    sample_rate_hz: float,
    latency_s: float = 0.0,
    float32: bool = False,
    prefix: str = "wingctl_ctrl",
    provenance: Provenance | None = None,
    state_labels: Sequence[str] | None = None,
) -> dict[str, str]:
    """Every exported file's text, by file name (see :func:`wingctl.export.export_c`)."""
    x = check_step(step, x0)
    check_prefix(prefix)
    if not (math.isfinite(sample_rate_hz) and sample_rate_hz > 0):
        raise ValueError(f"sample_rate_hz = {sample_rate_hz!r} Hz must be finite and > 0")
    if not (math.isfinite(latency_s) and latency_s >= 0):
        raise ValueError(f"latency_s = {latency_s!r} s must be finite and >= 0")
    labels = [f"x[{i}]" for i in range(x.size)] if state_labels is None else list(state_labels)
    if len(labels) != x.size:
        raise ValueError(f"{len(labels)} state labels for a state of {x.size}")
    prov = provenance or Provenance()
    code: GeneratedCode = generate(step, prefix, float32=float32)
    width = max(len(s) for s in labels)
    values = {
        "PREFIX": prefix,
        "UPREFIX": prefix.upper(),
        "VERSION": prov.wingctl_version or "(unknown)",
        "CONFIG": prov.config,
        "CONFIG_SHA256": prov.config_sha256,
        "RATE": _g(sample_rate_hz),
        "PERIOD": _g(1.0 / sample_rate_hz),
        "LATENCY": _g(latency_s),
        "REAL": code.real,
        "CASADI_VERSION": ca.__version__,
        "P_MIN": f"{prov.P_min:g}",
        "P_MAX": f"{prov.P_max:g}",
        "NX": str(x.size),
        "SZ_ARG": str(max(code.sizes["sz_arg"], len(INPUTS))),
        "SZ_RES": str(max(code.sizes["sz_res"], len(OUTPUTS))),
        "SZ_W": str(max(code.sizes["sz_w"], 1)),  # C has no arrays of size 0
        "SZ_IW": str(max(code.sizes["sz_iw"], 1)),
        "STATE_DOC": "\n".join(
            f" *   x[{i:2d}] {s:<{width}}  initially {v:.9g}"
            for i, (s, v) in enumerate(zip(labels, x, strict=True))
        ),
        "X0": ",\n".join(f"    {_g(v)}" for v in x),
        "MEASURED": MEASURED,
        "RAM": str(
            (2 * x.size + max(code.sizes["sz_w"], 1)) * (4 if float32 else 8)
            + 4 * max(code.sizes["sz_iw"], 1)
            + 16
        ),
    }
    files = {}
    root = resources.files(__package__) / "templates"
    for template, name in _FILES.items():
        text = (root / template).read_text(encoding="utf-8")
        text = re.sub(r"@([A-Z0-9_]+)@", lambda m: values[m.group(1)], text)
        files[name.format(p=prefix)] = text
    files[f"{code.name}.c"] = code.source
    files[f"{code.name}.h"] = code.header
    return files
