"""The kinds of command-line option the ``wingctl`` commands take: numeric and choice.

:class:`NumericOption` is one numeric option with its unit, valid range and
default (its parser, range check and help text derive from that one
definition); :class:`ChoiceOption` overrides a choice field of the
configuration.  The options themselves are listed in :mod:`wingctl.cli.options`.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..errors import ParameterError
from ..params import WingParams
from ..params.wing import field_range

__all__ = [
    "SEED_MAX",
    "ChoiceOption",
    "NumericOption",
    "choice_from_field",
    "degrees_hint",
    "from_field",
]

#: Largest seed: the range every common generator accepts (numpy's legacy RandomState too).
SEED_MAX = 2**32 - 1


def _g(v: float) -> str:
    return f"{v:g}" if math.isfinite(v) else ("inf" if v > 0 else "-inf")


@dataclass(frozen=True)
class NumericOption:
    """One numeric command-line option: what it is, its unit and its valid range.

    Attributes
    ----------
    flag : str
        The option, e.g. ``"--alpha"``.
    what : str
        What the value is, for the help text (``"angle of attack"``).
    unit : str
        SI unit (``""`` for counts and seeds).
    lo, hi : float
        Valid range; infinite only where ``data_range`` says what bounds it.
    why : str
        Why the range is what it is (for the docs and the tests; the help
        states the range only).
    integer : bool
        Integer values only.
    lo_open, hi_open : bool
        Whether the bounds themselves are excluded.
    metavar : str
        Placeholder in the usage line.
    range_label : str, optional
        How the help and the errors print the range (default from lo, hi).
    config_range : callable, optional
        ``params -> (lo, hi)``: a tighter range set by the configuration.
    config_range_text : str
        Its name in messages, e.g. ``"the pressure range"``.
    config_range_label : str
        Its bounds in the help, e.g. ``"[P_min, P_max]"``.
    data_range : str
        A bound the input data sets, checked when the data is read (help text).
    hint : callable, optional
        ``value -> str``: a hint appended to a range error.
    """

    flag: str
    what: str
    unit: str
    lo: float
    hi: float
    why: str
    integer: bool = False
    lo_open: bool = False
    hi_open: bool = False
    metavar: str = "X"
    range_label: str | None = None
    config_range: Callable[[WingParams], tuple[float, float]] | None = None
    config_range_text: str = ""
    config_range_label: str = ""
    data_range: str = ""
    hint: Callable[[float], str] | None = None

    # -- text ------------------------------------------------------------------------
    def range_text(self) -> str:
        """The valid range as interval text, e.g. ``[0, 1e+08]``."""
        if self.range_label is not None:
            return self.range_label
        lo_b = "(" if self.lo_open or self.lo == -math.inf else "["
        hi_b = ")" if self.hi_open or self.hi == math.inf else "]"
        fmt = (lambda v: str(int(v))) if self.integer else _g
        return f"{lo_b}{fmt(self.lo)}, {fmt(self.hi)}{hi_b}"

    def _unit(self) -> str:
        return f" {self.unit}" if self.unit else ""

    def help(self, default: Any = None, default_text: str | None = None, required=False) -> str:
        """The help text: what, unit, valid range, then the default (or "required")."""
        unit = f", {self.unit}" if self.unit else ""
        interval = self.range_text()[0] in "[("
        parts = [f"{self.what}{unit}; valid {self.range_text()}{self._unit() if interval else ''}"]
        if self.config_range_text:
            parts.append(
                f"and inside {self.config_range_text} {self.config_range_label} of the "
                "configuration"
            )
        if self.data_range:
            parts.append(self.data_range)
        text = ", ".join(parts)
        if required:
            return f"{text} (required)"
        if default_text is not None:
            return f"{text} (default: {default_text})"
        return f"{text} (default {_format(default)})"

    # -- checks ----------------------------------------------------------------------
    def _outside(self, v: float) -> bool:
        return (
            v < self.lo
            or v > self.hi
            or (self.lo_open and v == self.lo)
            or (self.hi_open and v == self.hi)
        )

    def _range_message(self, v: float) -> str:
        msg = (
            f"{self.flag} = {v!r}{self._unit()} is outside the valid range "
            f"{self.range_text()}{self._unit()}"
        )
        return msg + (f" ({self.hint(v)})" if self.hint is not None else "")

    def parse(self, text: str) -> float | int:
        """argparse ``type``: the value of ``text``, checked; else ``ArgumentTypeError``."""
        try:
            return self.check(self.convert(text))
        except ParameterError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    def convert(self, text: str) -> float | int:
        """``text`` as a finite number (an integer if :attr:`integer`), unchecked range."""
        s = text.strip()
        if self.integer:
            try:
                return int(s)
            except ValueError:
                raise ParameterError(f"{self.flag} must be an integer, got {text!r}") from None
        try:
            v = float(s)
        except ValueError:
            raise ParameterError(f"{self.flag} must be a number, got {text!r}") from None
        if not math.isfinite(v):
            raise ParameterError(f"{self.flag} must be finite, got {text!r}")
        return v

    def check(self, value: float | int) -> float | int:
        """``value`` if inside the valid range, else :class:`ParameterError`."""
        if self._outside(value):
            raise ParameterError(self._range_message(value))
        return value

    def check_config(self, value: float | None, params: WingParams) -> None:
        """Check ``value`` against the configuration's range (no-op if None or no such range)."""
        if value is None or self.config_range is None:
            return
        lo, hi = self.config_range(params)
        if not lo <= value <= hi:
            raise ParameterError(
                f"{self.flag} = {value!r}{self._unit()} is outside {self.config_range_text} "
                f"[{_g(lo)}, {_g(hi)}]{self._unit()} of the configuration {params.name!r}"
            )


def _format(v: Any) -> str:
    if isinstance(v, float):
        return _g(v)
    return str(v)


def from_field(flag: str, field: str, what: str, metavar: str, **kwargs) -> NumericOption:
    """A :class:`NumericOption` with the range, unit and reason of a WingParams field."""
    m = {f.name: f for f in dataclasses.fields(WingParams)}[field].metadata
    return NumericOption(
        flag=flag,
        what=what,
        **field_range(field),
        why=f"the range of WingParams.{field}: {m['why']}",
        metavar=metavar,
        **kwargs,
    )


def degrees_hint(v: float) -> str:
    return f"angles are in radians: {v:g} deg would be {math.radians(v):.4g} rad"


# -- choice options: a WingParams field with a fixed set of values ---------------------------
@dataclass(frozen=True)
class ChoiceOption:
    """A command-line option that overrides a choice field of the configuration.

    Attributes
    ----------
    flag : str
        The option, e.g. ``"--hydro"``.
    field : str
        The :class:`~wingctl.params.WingParams` field it sets (``"hydro"``).
    what : str
        What the value is, for the help text.
    choices : tuple of str
        The valid values: the field's own.
    """

    flag: str
    field: str
    what: str
    choices: tuple[str, ...]

    def help(self) -> str:
        """The help text: what, the choices and the default (the configuration's)."""
        return (
            f"{self.what}: {', '.join(self.choices)} (default: the configuration's "
            f"{self.field}, {getattr(WingParams(), self.field)!r} for the paper's wing)"
        )


def choice_from_field(flag: str, field: str, what: str) -> ChoiceOption:
    """A :class:`ChoiceOption` with the values of a WingParams choice field."""
    m = {f.name: f for f in dataclasses.fields(WingParams)}[field].metadata
    if m["kind"] != "choice":
        raise ValueError(f"WingParams.{field} is not a choice field")
    return ChoiceOption(flag, field, what, tuple(m["choices"]))
