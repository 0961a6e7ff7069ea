"""Every numeric option of the ``wingctl`` commands: unit, valid range and default, once.

:data:`OPTIONS` maps each option (``"--alpha"``, ``"--dt"``, ...) to a
:class:`NumericOption`.  Commands add their numeric options only through
:func:`add_numeric`, so that

- the value is converted and range-checked by argparse, before any work
  starts (exit status 2, one line naming the option, the value and the range);
- the help text states the unit, the valid range and the default, generated
  from the same definition (it cannot drift from the check);
- options that set a physical parameter take their range from the
  :class:`~wingctl.params.WingParams` field (``--lift-ref`` is ``F_ref``,
  ``--pressure`` is ``P_hold``), so the CLI and the API agree.

Ranges that depend on the configuration or on the input data (a held
pressure inside [P_min, P_max]; a noise rate at most the input's rate) are
stated in the help and checked as soon as the configuration or the data is
read, still before the computation (:meth:`NumericOption.check_config`).

>>> OPTIONS["--alpha"].parse("0.1")
0.1
>>> try:
...     OPTIONS["--alpha"].parse("5")
... except argparse.ArgumentTypeError as exc:
...     print(exc)  # doctest: +NORMALIZE_WHITESPACE
--alpha = 5.0 rad is outside the valid range [-pi/2, pi/2] rad (angles are in
radians: 5 deg would be 0.08727 rad)
>>> OPTIONS["--dt"].help(0.02)
'sample time of the gust runs, s; valid [0.0001, 0.1] s (default 0.02)'
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from ..errors import ParameterError
from ..params import WingParams
from ..params.bounds import ALPHA_LIMIT

__all__ = [
    "CHOICES",
    "OPTIONS",
    "SEED_MAX",
    "ChoiceOption",
    "NumericOption",
    "add_choice",
    "add_numeric",
    "from_field",
    "interval",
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
        unit=m["unit"],
        lo=m["lo"],
        hi=m["hi"],
        lo_open=m["lo_open"],
        hi_open=m["hi_open"],
        why=f"the range of WingParams.{field}: {m['why']}",
        metavar=metavar,
        **kwargs,
    )


def _degrees_hint(v: float) -> str:
    return f"angles are in radians: {v:g} deg would be {math.radians(v):.4g} rad"


_TABLE = [
    NumericOption(
        "--alpha",
        "angle of attack",
        "rad",
        -ALPHA_LIMIT,
        ALPHA_LIMIT,
        why="the model's range (wingctl.params.bounds.ALPHA_LIMIT); beyond it the "
        "attached-flow lift "
        "means nothing, and a value in degrees passed as radians lands there",
        metavar="RAD",
        range_label="[-pi/2, pi/2]",
        hint=_degrees_hint,
    ),
    from_field("--lift-ref", "F_ref", "lift reference", "N"),
    from_field(
        "--pressure",
        "P_hold",
        "held pressure",
        "PA",
        config_range=lambda p: (p.P_min, p.P_max),
        config_range_text="the pressure range",
        config_range_label="[P_min, P_max]",
    ),
    NumericOption(
        "--noise-std",
        "e-skin noise standard deviation",
        "rad",
        0.0,
        math.pi / 2,
        why="a noise std beyond the quarter turn of the tail's whole curvature range "
        "carries no measurement",
        metavar="RAD",
    ),
    NumericOption(
        "--noise-rate",
        "e-skin noise sample rate",
        "Hz",
        0.0,
        1e6,
        lo_open=True,
        why="1 MHz is beyond any e-skin readout; the input's rate bounds it first",
        metavar="HZ",
        data_range="at most the input rows' rate",
    ),
    NumericOption(
        "--dropout",
        "e-skin dropout T0:T1",
        "s",
        -math.inf,
        math.inf,
        why="times on the input's time axis; the interval must contain one of its samples",
        metavar="T0:T1",
        range_label="T0 < T1, overlapping the input's time axis",
    ),
    NumericOption(
        "--seed",
        "seed of the random numbers",
        "",
        0,
        SEED_MAX,
        integer=True,
        why="the seeds every common generator accepts (numpy's legacy RandomState too)",
        metavar="N",
    ),
    NumericOption(
        "--n",
        "number of runs",
        "",
        1,
        1_000_000,
        integer=True,
        why="a million runs take hours on two cores and a table of about 120 MB",
        metavar="N",
    ),
    NumericOption(
        "--budget",
        "designs the tuner evaluates",
        "",
        8,
        100_000,
        integer=True,
        why="the screen and every disk-margin level of the refinement need a few designs; "
        "each costs about 3 s on one core, so 100 000 take about two days on two cores",
        metavar="N",
    ),
    NumericOption(
        "--png-page",
        "page of the report to write as PNG",
        "",
        1,
        1000,
        integer=True,
        why="pages count from 1; the report has a few dozen (a page past its end is an "
        "error naming the page count, once the report is laid out)",
        metavar="N",
    ),
    NumericOption(
        "--workers",
        "worker processes",
        "",
        1,
        1024,
        integer=True,
        why="more processes than CPUs only add overhead",
        metavar="W",
    ),
    NumericOption(
        "--dt",
        "sample time of the gust runs",
        "s",
        1e-4,
        0.1,
        why="at most a tenth of the shortest gust of the default uncertainty (1 s): coarser "
        "grids change the metrics (lift RMSE by 2 % at dt = 1 s) and past twice the gust "
        "train's length leave no samples; below 0.1 ms only memory grows",
        metavar="S",
    ),
    NumericOption(
        "--sample-rate",
        "sample rate of the e-skin, the pressure sensor and the digital controller",
        "Hz",
        0.0,
        1e5,
        lo_open=True,
        why="wingctl.sampled.Sampling's range; the design sets a tighter lower bound (the "
        "Nyquist frequency above the loop's fastest gain crossover, "
        "wingctl.sampled.min_sample_rate: 7.06 Hz for the paper's)",
        metavar="HZ",
        data_range="and at least the design's minimum sample rate (7.06 Hz for the paper's)",
    ),
    NumericOption(
        "--latency",
        "delay from a sample to its pressure command reaching the actuator",
        "s",
        0.0,
        3600.0,
        why="any delay >= 0, also a fraction of a period; an hour bounds it (only "
        "finiteness matters physically)",
        metavar="S",
    ),
    NumericOption(
        "--eskin-scale",
        "e-skin scale g of the reading g theta + b",
        "",
        0.0,
        10.0,
        lo_open=True,
        why="the e-skin block's range: a scale <= 0 reads no curvature or its opposite",
        metavar="G",
    ),
    NumericOption(
        "--eskin-bias",
        "e-skin bias b of the reading g theta + b",
        "rad",
        -math.pi / 2,
        math.pi / 2,
        why="the e-skin block's range: a quarter turn is the tail's whole curvature range",
        metavar="RAD",
        range_label="[-pi/2, pi/2]",
        hint=_degrees_hint,
    ),
    NumericOption(
        "--posterior",
        "MCMC steps per walker of the posterior check",
        "",
        20,
        100_000,
        integer=True,
        why="half the steps are burn-in, so fewer than 20 leave no chain; each step costs "
        "one simulation per walker: 100 000 steps of 8 walkers on a 60 s series at 100 Hz "
        "take about 9 hours",
        metavar="STEPS",
    ),
]

#: Every numeric option of every command, by flag (read-only).
OPTIONS: Mapping[str, NumericOption] = MappingProxyType({o.flag: o for o in _TABLE})


def add_numeric(
    parser: argparse.ArgumentParser,
    flag: str,
    *,
    default: Any = None,
    default_text: str | None = None,
    required: bool = False,
    what: str | None = None,
    **kwargs,
) -> argparse.Action:
    """Add the option ``flag`` of :data:`OPTIONS` to ``parser``, checked, with its help.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    flag : str
        A key of :data:`OPTIONS`.
    default : optional
        The default value (must be inside the valid range), or None.
    default_text : str, optional
        How the help names a None default (e.g. "the configuration's F_ref").
    required : bool
        The option must be given.
    what : str, optional
        Replaces the option's description in the help (same range and unit).
    **kwargs
        Passed to ``add_argument`` (e.g. ``action="append"``, or ``type=`` for
        a composite value such as ``--dropout``, see :func:`interval`).

    Returns
    -------
    argparse.Action
    """
    opt = OPTIONS[flag]
    if what is not None:
        opt = dataclasses.replace(opt, what=what)
    if default is not None:
        opt.check(default)  # a default outside its own range is a bug
    elif not required and default_text is None:
        raise ValueError(f"{flag}: a None default needs default_text for the help")
    kwargs.setdefault("type", opt.parse)
    if kwargs.get("action") == "append" and default is None:
        default = []
    return parser.add_argument(
        flag,
        default=default,
        required=required,
        metavar=opt.metavar,
        help=opt.help(default, default_text, required),
        **kwargs,
    )


def interval(flag: str) -> Callable[[str], tuple[float, float]]:
    """argparse ``type`` of a ``T0:T1`` option: two values of ``OPTIONS[flag]``, T0 < T1."""
    opt = OPTIONS[flag]

    def conv(text: str) -> tuple[float, float]:
        parts = text.split(":")
        if len(parts) != 2:
            raise argparse.ArgumentTypeError(f"{flag} must be T0:T1{opt._unit()}, got {text!r}")
        try:
            t0, t1 = (opt.check(opt.convert(x)) for x in parts)
        except ParameterError as exc:
            raise argparse.ArgumentTypeError(f"{flag} {text!r}: {exc}") from None
        if not t1 > t0:
            raise argparse.ArgumentTypeError(f"{flag} {text!r}: T1 must be greater than T0")
        return t0, t1

    return conv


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


#: Every choice option, by flag (read-only).
CHOICES: Mapping[str, ChoiceOption] = MappingProxyType(
    {
        o.flag: o
        for o in (
            choice_from_field(
                "--hydro",
                "hydro",
                "hydrodynamics of the wing: quasi-steady (the paper) or unsteady (added mass "
                "and lift lag in water; the observer keeps the paper's quasi-steady model)",
            ),
        )
    }
)


def add_choice(parser: argparse.ArgumentParser, flag: str) -> argparse.Action:
    """Add the choice option ``flag`` of :data:`CHOICES` to ``parser``.

    The value (None when absent: the configuration's field is kept) is stored
    under the field's name; :func:`wingctl.cli._main.load_params` applies it.
    """
    opt = CHOICES[flag]
    return parser.add_argument(
        flag, dest=opt.field, choices=opt.choices, default=None, help=opt.help()
    )
