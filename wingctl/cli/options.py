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
from types import MappingProxyType
from typing import Any

from ..errors import ParameterError
from ..params.bounds import ALPHA_LIMIT
from .option_types import (
    SEED_MAX,
    ChoiceOption,
    NumericOption,
    choice_from_field,
    degrees_hint,
    from_field,
)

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
        hint=degrees_hint,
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
        hint=degrees_hint,
    ),
    NumericOption(
        "--eskin-drift",
        "e-skin drift: the bias b grows at this rate from the start of the run",
        "rad/s",
        -1e-2,
        1e-2,
        why="10 mrad/s would move the bias by a whole e-skin budget (about 20 mrad, L7) "
        "in 2 s: far beyond any creep of a silicone sensor, more likely a unit slip",
        metavar="RAD_PER_S",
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
