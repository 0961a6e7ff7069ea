"""Field metadata and checks behind :class:`~wingctl.params.WingParams`."""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import field
from typing import Any

from ..errors import ParameterError

__all__ = ["ParameterError", "check_field", "param", "range_text"]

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
