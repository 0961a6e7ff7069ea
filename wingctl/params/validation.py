"""Field metadata and checks behind :class:`~wingctl.params.WingParams`."""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import field
from functools import lru_cache
from typing import Any

import numpy as np

from ..errors import ParameterError

__all__ = ["ParameterError", "check_consistency", "check_field", "param", "range_text"]

_INF = math.inf


def param(
    default,
    unit,
    source,
    lo=-_INF,
    hi=_INF,
    *,
    lo_open=False,
    hi_open=False,
    section="",
    kind="real",
    length=None,
    choices=None,
    doc="",
    why="",
    inf_ok=False,
):
    """A dataclass field carrying unit, source, valid range and TOML section.

    ``kind="choice"`` makes a string field that must be one of ``choices``.
    ``inf_ok=True`` also accepts ``+inf`` beside the finite range ``[lo, hi]``: a
    value meaning "none" (an infinite time constant: no leak), not a large number.
    ``why`` justifies the valid range ``[lo, hi]`` (shown by
    ``WingParams.describe()``): every real field has finite bounds, so a value
    far outside physical sense (a Young's modulus of 1e300 Pa) is refused by
    name before any computation.
    """
    meta = dict(
        unit=unit,
        source=source,
        lo=lo,
        hi=hi,
        lo_open=lo_open,
        hi_open=hi_open,
        section=section,
        kind=kind,
        length=length,
        choices=tuple(choices) if choices is not None else None,
        doc=doc,
        why=why,
        inf_ok=bool(inf_ok),
    )
    return field(default=default, metadata=meta)


def range_text(m: dict[str, Any]) -> str:
    """The valid range of a field as interval text, e.g. ``(0, inf)``."""
    if m.get("choices"):
        return "one of " + ", ".join(repr(c) for c in m["choices"])
    lo, hi = m["lo"], m["hi"]
    if lo == -_INF and hi == _INF:
        return "any finite value"
    lo_b = "(" if m["lo_open"] or lo == -_INF else "["
    hi_b = ")" if m["hi_open"] or hi == _INF else "]"

    def fmt(v: float) -> str:
        return "inf" if v == _INF else ("-inf" if v == -_INF else f"{v:g}")

    text = f"{lo_b}{fmt(lo)}, {fmt(hi)}{hi_b}"
    return text + " or inf" if m.get("inf_ok") else text


def check_real(name: str, value: Any, m: dict[str, Any]) -> float:
    """A finite real inside the field's range, as float; else ParameterError."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    unit = f" {m['unit']}" if m["unit"] else ""
    if v == _INF and m.get("inf_ok"):
        return v
    if not math.isfinite(v):
        raise ParameterError(
            f"{name} = {value!r}{unit} is not finite; valid range {range_text(m)}"
        )
    lo, hi = m["lo"], m["hi"]
    if v < lo or (m["lo_open"] and v == lo) or v > hi or (m["hi_open"] and v == hi):
        raise ParameterError(
            f"{name} = {value!r}{unit} is outside its valid range {range_text(m)}{unit}"
        )
    return v


def check_field(f: dataclasses.Field, value: Any) -> Any:
    """Validate and normalise one field's value (float, int, str or tuple of float)."""
    m = f.metadata
    kind = m["kind"]
    if kind == "str":
        if not isinstance(value, str):
            raise ParameterError(f"{f.name} must be a string, got {value!r}")
        return value
    if kind == "choice":
        if not isinstance(value, str) or value not in m["choices"]:
            raise ParameterError(f"{f.name} = {value!r} is not valid; valid: {range_text(m)}")
        return value
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise ParameterError(f"{f.name} must be an integer, got {value!r}")
        check_real(f.name, value, m)
        return int(value)
    if kind == "poly":
        if isinstance(value, str | bytes) or not hasattr(value, "__len__"):
            raise ParameterError(
                f"{f.name} must be a sequence of {m['length']} real numbers, got {value!r}"
            )
        if len(value) != m["length"]:
            raise ParameterError(
                f"{f.name} must have {m['length']} entries, got {len(value)}: {value!r}"
            )
        return tuple(check_real(f"{f.name}[{i}]", v, m) for i, v in enumerate(value))
    return check_real(f.name, value, m)


def check_consistency(p) -> None:
    """The checks of a WingParams that involve several fields (ranges, polynomials).

    Raises
    ------
    ParameterError
        Naming the fields, their values and what they must satisfy.
    """
    if not p.P_max > p.P_min:
        raise ParameterError(f"P_max = {p.P_max!r} Pa must be greater than P_min = {p.P_min!r} Pa")
    if not p.P_min <= p.P_hold <= p.P_max:
        raise ParameterError(
            f"P_hold = {p.P_hold!r} Pa is outside the pressure range "
            f"[P_min, P_max] = [{p.P_min:g}, {p.P_max:g}] Pa"
        )
    _check_polynomials(p.h_poly, p.I_t_poly, p.P_min, p.P_max)


@lru_cache(maxsize=64)
def _check_polynomials(h_poly: tuple, I_t_poly: tuple, P_min: float, P_max: float) -> None:
    """The polynomial checks of :func:`check_consistency` (kept per argument set: a Monte
    Carlo builds thousands of wings that share their polynomials; a failed check raises
    every time, nothing is kept of it)."""
    s = np.linspace(0.0, 1.0, 201)
    if np.any(np.polyval(h_poly, s) <= 0.0):
        raise ParameterError(
            f"h_poly = {h_poly!r} gives a non-positive half-thickness h(s) on "
            "s in [0, 1]; the valid range is h(s) > 0 m on the whole tail"
        )
    P = np.linspace(P_min, P_max, 201)
    if np.any(np.polyval(I_t_poly, P) <= 0.0):
        raise ParameterError(
            f"I_t_poly = {I_t_poly!r} gives a non-positive tube second moment "
            f"I_t(P) on [P_min, P_max] = [{P_min}, {P_max}] Pa; valid: > 0 m^4"
        )
    dI = np.polyder(np.asarray(I_t_poly, dtype=float))
    cand = [P_min, P_max]
    for root in np.roots(np.polyder(dI)) if dI.size > 1 else []:
        if abs(root.imag) < 1e-12 * max(1.0, abs(root)) and P_min < root.real < P_max:
            cand.append(float(root.real))
    slope = min(float(np.polyval(dI, c)) for c in cand)
    if not slope > 0.0:
        at = min(cand, key=lambda c: float(np.polyval(dI, c)))
        raise ParameterError(
            f"I_t_poly = {I_t_poly!r} is not increasing on [P_min, P_max] = "
            f"[{P_min}, {P_max}] Pa (dI_t/dP = {slope:.3g} m^4/Pa at P = "
            f"{at:.6g} Pa); the tubes must stiffen with pressure (Sec. II-C), so "
            "that each tube stiffness k_a is reached by exactly one pressure (trim)"
        )
