"""The design specification: what a design must achieve to pass, read from ``[spec]`` in TOML.

A wing configuration may carry a ``[spec]`` table beside its parameters;
:meth:`DesignSpec.from_toml` reads it (:meth:`WingParams.from_toml
<wingctl.params.WingParams.from_toml>` ignores it).  Every key is optional:
the defaults below are what a demanding user of the paper's wing would
accept, each with its reason (``DesignSpec.describe()``, and
``docs/spec.md`` at length).  The report judges a design line by line
against it (:mod:`wingctl.studies.compliance`).

Examples
--------
>>> from wingctl.params.spec import DesignSpec
>>> spec = DesignSpec(phase_margin_min_deg=30.0)
>>> spec.phase_margin_min_deg, spec.delay_margin_min_s
(30.0, 0.04)
>>> print(spec.to_toml().splitlines()[1])
[spec]
"""

from __future__ import annotations

import dataclasses
import difflib
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .validation import ParameterError, check_field, param, range_text

__all__ = ["DesignSpec"]


def _line(default, unit, lo, hi, doc, why, *, lo_open=True):
    """A requirement field: :func:`~.validation.param` metadata plus the reason ``why``."""
    f = param(default, unit, "wingctl spec", lo, hi, lo_open=lo_open, section="spec", doc=doc)
    return dataclasses.field(default=default, metadata={**f.metadata, "why": why})


@dataclass(frozen=True)
class DesignSpec:
    """Requirements of a gust-rejection design, each a pass/fail line of the report.

    All values are SI (times in s, lift in N); margins in deg and dB, as
    engineers state them.  Out-of-range values raise
    :class:`~wingctl.ParameterError` naming the key and its valid range.

    Attributes
    ----------
    gust_rmse_ratio_max : float
        Largest ratio of the lift RMSE with control to the RMSE at constant
        pressure on the gust set (dimensionless).
    steady_lift_error_max : float
        Largest steady lift error inside the full-rejection range, N.
    phase_margin_min_deg : float
        Smallest phase margin at every break of the loop, over the envelope, deg.
    gain_margin_min_db : float
        Smallest gain margin at every break, both ways (the loop gain may fall
        and rise by this much), over the envelope, dB.
    delay_margin_min_s : float
        Smallest delay margin at the e-skin measurement over the envelope, s.
    step_limit_time_max_s : float
        Longest time the pressure command may sit at a limit during the
        +-5 deg steps, s.
    gust_limit_fraction_max : float
        Largest fraction of the gust set with the pressure command at a limit.
    settling_band : float
        Half-width of the settling band of the lift, as a fraction of F_ref.
    settling_time_max_s : float
        Longest settling time of the lift into that band after each +-5 deg
        step, s.
    disk_margin_min : float
        Smallest balanced disk margin alpha (skew 0) at every break, over the
        envelope and the e-skin scale range (dimensionless; ``wingctl tune``).
    eskin_scale_min, eskin_scale_max : float
        The e-skin scale range the loop must stay stable for (dimensionless).
    sample_rate_hz : float
        Sample rate of the implemented observer and controller, Hz.
    latency_s : float
        Latency of the e-skin reading to the pressure command, s.
    """

    gust_rmse_ratio_max: float = _line(
        0.8, "", 0.0, 10.0,
        "lift RMSE with control / at constant pressure, gust set",
        "control must remove at least 20 % of the gust lift error to pay for an actuated "
        "wing; the same bound as the tuning target of issue 12",
    )  # fmt: skip
    steady_lift_error_max: float = _line(
        0.002, "N", 0.0, 1.0,
        "steady lift error inside the full-rejection range",
        "1 % of the paper's 0.2 N reference; integral action makes the nominal error zero, "
        "so this line catches model and sensor errors (about 15 mN per mrad of e-skin bias)",
    )  # fmt: skip
    phase_margin_min_deg: float = _line(
        45.0, "deg", 0.0, 90.0,
        "phase margin at every break, over the envelope",
        "45 deg is the classical bound for a well-damped loop (MIL-F-9490D; Skogestad and "
        "Postlethwaite, Sec. 2.4.3, ask 30 deg at least)",
    )  # fmt: skip
    gain_margin_min_db: float = _line(
        6.0, "dB", 0.0, 60.0,
        "gain margin at every break, both ways, over the envelope",
        "6 dB: the loop survives half or twice its gain, e.g. a sensor calibrated 2x "
        "off (MIL-F-9490D; Skogestad and Postlethwaite ask GM > 2)",
    )  # fmt: skip
    delay_margin_min_s: float = _line(
        0.04, "s", 0.0, 10.0,
        "delay margin at the e-skin measurement, over the envelope",
        "twice 20 ms, the latency budget of a 100 Hz e-skin (one sample of computation, "
        "one of sensor latency; issue 12's target), so that drift does not reach it",
    )  # fmt: skip
    step_limit_time_max_s: float = _line(
        0.5, "s", 0.0, 1000.0,
        "time with the pressure command at a limit, +-5 deg steps",
        "the steps lie inside the full-rejection range; a saturated loop runs open, so "
        "beyond half an actuator time constant (tau_p/2) its margins no longer describe it",
        lo_open=False,
    )  # fmt: skip
    gust_limit_fraction_max: float = _line(
        0.25, "", 0.0, 1.0,
        "fraction of the gust set with the pressure command at a limit",
        "above a quarter of the time the lift is set by the pressure limits, not by the "
        "controller: the wing lacks authority for the gust set",
        lo_open=False,
    )  # fmt: skip
    settling_band: float = _line(
        0.02, "", 0.0, 1.0,
        "settling band of the lift, fraction of F_ref",
        "the 2 % criterion of settling time (Ogata, Modern Control Engineering, Sec. 5-3)",
    )  # fmt: skip
    settling_time_max_s: float = _line(
        3.0, "s", 0.0, 1000.0,
        "settling time of the lift into the band after each +-5 deg step",
        "faster than the bare actuator's own 2 % settling, ln(50) tau_p = 3.9 s: the loop "
        "must add speed, not only accuracy",
    )  # fmt: skip

    disk_margin_min: float = _line(
        0.3, "", 0.0, 2.0,
        "balanced disk margin at every break, envelope and e-skin scales",
        "alpha = 0.3 tolerates a simultaneous gain change in [0.74, 1.35] and phase change "
        "of +-17 deg at every frequency (Seiler, Packard and Gahinet, IEEE CSM 2020): "
        "about 3 times the +-10 % e-skin scale in log gain, and the phase of an unmodelled "
        "20 ms delay up to 15 rad/s",
    )  # fmt: skip
    eskin_scale_min: float = _line(
        0.9, "", 0.0, 1.0,
        "smallest e-skin scale the loop must tolerate",
        "a capacitive e-skin's gain drifts by several percent with temperature, "
        "hydration and creep of the silicone; 10 % is issue 12's target",
    )  # fmt: skip
    eskin_scale_max: float = _line(
        1.1, "", 1.0, 10.0,
        "largest e-skin scale the loop must tolerate",
        "the same 10 % drift upwards (issue 12's target)",
        lo_open=False,
    )  # fmt: skip
    sample_rate_hz: float = _line(
        100.0, "Hz", 0.0, 1e6,
        "sample rate of the implemented observer and controller",
        "the paper's tuning assumes a 100 Hz e-skin (R = sigma^2 / f_s); issue 12's target",
    )  # fmt: skip
    latency_s: float = _line(
        0.02, "s", 0.0, 1.0,
        "latency of the e-skin reading to the pressure command",
        "one sample of sensor read-out and one of computation at 100 Hz (issue 12's "
        "target)",
        lo_open=False,
    )  # fmt: skip

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, check_field(f, getattr(self, f.name)))

    def replace(self, **changes: Any) -> DesignSpec:
        """A copy with some requirements changed (validated again)."""
        return dataclasses.replace(self, **changes)

    @classmethod
    def describe(cls) -> list[dict[str, Any]]:
        """Every requirement: name, default, unit, valid range, meaning and why."""
        default = cls()
        return [
            dict(
                name=f.name,
                value=getattr(default, f.name),
                unit=f.metadata["unit"],
                range=range_text(f.metadata),
                doc=f.metadata["doc"],
                why=f.metadata["why"],
            )
            for f in dataclasses.fields(cls)
        ]

    def to_toml(self) -> str:
        """The ``[spec]`` table as commented TOML (append it to a wing configuration)."""
        lines = ["# design specification (wingctl.params.spec.DesignSpec)", "[spec]"]
        for f in dataclasses.fields(self):
            unit = f" [{f.metadata['unit']}]" if f.metadata["unit"] else ""
            lines.append(f"{f.name} = {getattr(self, f.name)!r}  # {f.metadata['doc']}{unit}")
        return "\n".join(lines) + "\n"

    @classmethod
    def from_dict(cls, table: dict[str, Any], source: str = "[spec]") -> DesignSpec:
        """Build from the ``[spec]`` table of a configuration (a mapping)."""
        if not isinstance(table, dict):
            raise ParameterError(f"{source}: 'spec' must be a table ([spec]), got {table!r}")
        names = [f.name for f in dataclasses.fields(cls)]
        for key in table:
            if key not in names:
                close = difflib.get_close_matches(key, names, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise ParameterError(
                    f"{source}: unknown key [spec] {key!r}{hint}; valid keys: {', '.join(names)}"
                )
        try:
            return cls(**table)
        except ParameterError as exc:
            raise ParameterError(f"{source}: [spec] {exc}") from None

    @classmethod
    def from_toml(cls, path: str | Path) -> DesignSpec:
        """Read the ``[spec]`` table of a TOML file; no table (or no key) gives the defaults.

        Raises
        ------
        ParameterError
            For a missing or malformed file, an unknown key or a value out of
            its range, naming the file and the key.
        """
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise ParameterError(f"configuration file not found: {path}") from None
        except IsADirectoryError:
            raise ParameterError(f"configuration path is a directory: {path}") from None
        except UnicodeDecodeError as exc:
            raise ParameterError(f"{path}: not a UTF-8 text file ({exc.reason})") from None
        except tomllib.TOMLDecodeError as exc:
            raise ParameterError(f"{path}: malformed TOML: {exc}") from None
        return cls.from_dict(data.get("spec", {}), source=str(path))
