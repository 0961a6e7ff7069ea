"""Every constant of the paper, in one frozen, validated dataclass.

The paper is Cook et al., "Gust Estimation and Rejection with a Disturbance
Observer for Proprioceptive Underwater Soft Morphing Wings".  Each field
carries its SI unit, the equation (or section) it comes from and its valid
range as dataclass metadata; :class:`WingParams` checks every value on
construction.  Where the printed paper has a slip, the field documents the
reading wingctl takes (details and evidence in ``docs/paper-notes.md``).

Polynomials are stored highest power first, as printed in the paper and as
:func:`numpy.polyval` expects.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["PAPER", "ParameterError", "WingParams"]

_INF = math.inf


class ParameterError(ValueError):
    """A parameter outside its valid range, of the wrong type, or unknown."""


def _p(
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
    doc="",
):
    """A dataclass field with unit, source, valid range and TOML section."""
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
        doc=doc,
    )
    return field(default=default, metadata=meta)


@dataclass(frozen=True)
class WingParams:
    """Physical constants, limits and design gains of a soft morphing wing.

    The defaults are the paper's wing.  All quantities are SI; angles are in
    radians.  Construct with keyword arguments to describe another wing, or
    read a TOML file with :meth:`from_toml`.  Invalid values raise
    :class:`ParameterError` (a :class:`ValueError`) naming the field and its
    valid range.

    Attributes
    ----------
    name : str
        Name of the configuration (shown on reports).
    L_R : float
        Length of the rigid nose, m (Sec. II-A).
    L_T : float
        Length of the soft tail, m (Sec. II-A, Eq. forwardkinematics).
    w : float
        Width (span) of the wing, m (Sec. II-A).
    h_poly : tuple of 3 float
        Half-thickness h(s) = h2 s^2 + h1 s + h0 of the tail, m, with s in
        [0, 1] the normalised arc length (Eq. h(s)equation).
    r : float
        Mean radius of one hydraulic tube, m (Eq. wingstiffness).
    n_tubes : int
        Number of hydraulic tubes (Sec. II-A: two).  Multiplies both the
        hole subtracted in Eq. (wingstiffness) and the tube stiffness
        K_a of Eq. (actuatingstiffness); Table I's tau_l column needs the
        factor (see docs/paper-notes.md).
    rho : float
        Density of the silicone (Ecoflex 00-30), kg/m^3 (Eq. massdistribution).
    E_w : float
        Young's modulus of the silicone, lambda_w, Pa (Eq. wingstiffness).
    E_t : float
        Young's modulus of the tube rubber, lambda_t, Pa (Eq. tubestiffness).
    I_t_poly : tuple of 4 float
        Second moment of area of one tube versus pressure, I_t(P) in m^4
        with P in Pa, cubic, highest power first (Eq. stiffnesspressure).
    theta_nat : float
        Natural curvature angle of the tubes, rad (Eq. actuatingstiffness:
        pi/4).
    d : float
        Mean local damping coefficient, N m s/rad (Eq. pccdamping); the
        modal damping is d/2.
    rho_f : float
        Density of the fluid (water), kg/m^3 (Eq. l).
    U : float
        Free-stream flow speed, m/s (Eq. l).
    drag_ratio : float
        Drag per unit lift in the force distribution, dimensionless
        (Eq. forcedistribution: |F_l/2|, i.e. 0.5).
    F_theta, F_alpha, F_0 : float
        Linear lift fit F_l = F_theta*theta + F_alpha*alpha + F_0 in N/rad,
        N/rad and N (Eq. flexpanded).
    tau_theta, tau_alpha, tau_0 : float
        Linear lift-torque fit tau_l = tau_theta*theta + tau_alpha*alpha +
        tau_0 in N m/rad, N m/rad and N m (Eq. tlexpanded).
    tau_p : float
        Time constant of the pressure actuator, s (Eq. pressure).
    P_min, P_max : float
        Pressure limits, Pa: the range of the experiments (Table I,
        Sec. III-A: 0 to 80 kPa).  The controller saturates its command here.
    kp : float
        Proportional gain of the curvature PI controller, Pa/rad (Sec. III-B).
    ki : float
        Integral gain of the curvature PI controller, Pa/(rad s) (Sec. III-B).
    kt : float
        Back-calculation (anti-windup) tracking gain, 1/s.  Not in the paper;
        the default 1/tau_p re-aligns the integrator at the actuator's speed.
    F_ref : float
        Design lift reference, N (Sec. III-B: 0.2 N).
    P_hold : float
        Constant pressure of the uncontrolled comparison wing, Pa
        (Sec. III-B: 53582 Pa, "known from experiments").
    Q_diag : tuple of 3 float
        Diagonal of the EKF process-noise covariance for [theta, theta_dot,
        alpha], in rad^2/s, rad^2/s^3 and rad^2/s (Eq. P, Sec. III-A).
    R : float
        EKF measurement-noise covariance of the e-skin, rad^2 s (Sec. III-A).
    """

    name: str = _p("paper wing", "", "", kind="str", section="", doc="configuration name")
    # -- geometry ----------------------------------------------------------------
    L_R: float = _p(
        0.0785, "m", "Sec. II-A", 0, lo_open=True, section="geometry", doc="rigid nose length"
    )
    L_T: float = _p(
        0.1165, "m", "Sec. II-A", 0, lo_open=True, section="geometry", doc="soft tail length"
    )
    w: float = _p(
        0.12, "m", "Sec. II-A", 0, lo_open=True, section="geometry", doc="wing width (span)"
    )
    h_poly: tuple[float, float, float] = _p(
        (-1.362e-2, -5.626e-4, 1.419e-2),
        "m",
        "Eq. (h(s)equation)",
        kind="poly",
        length=3,
        section="geometry",
        doc="half-thickness h(s), highest power first",
    )
    r: float = _p(
        0.0075,
        "m",
        "Eq. (wingstiffness)",
        0,
        lo_open=True,
        section="geometry",
        doc="tube mean radius",
    )
    n_tubes: int = _p(
        2,
        "",
        "Sec. II-A, Table I",
        1,
        kind="int",
        section="geometry",
        doc="number of hydraulic tubes",
    )
    # -- material ----------------------------------------------------------------
    rho: float = _p(
        1064.6,
        "kg/m^3",
        "Eq. (massdistribution)",
        0,
        lo_open=True,
        section="material",
        doc="silicone density",
    )
    E_w: float = _p(
        100e3,
        "Pa",
        "Eq. (wingstiffness)",
        0,
        lo_open=True,
        section="material",
        doc="silicone Young's modulus lambda_w",
    )
    E_t: float = _p(
        1.7e6,
        "Pa",
        "Eq. (tubestiffness)",
        0,
        lo_open=True,
        section="material",
        doc="tube Young's modulus lambda_t",
    )
    I_t_poly: tuple[float, float, float, float] = _p(
        (4.058e-23, -2.030e-18, 4.125e-14, 2.129e-9),
        "m^4 (P in Pa)",
        "Eq. (stiffnesspressure)",
        kind="poly",
        length=4,
        section="material",
        doc="tube second moment of area I_t(P), highest power first",
    )
    theta_nat: float = _p(
        math.pi / 4,
        "rad",
        "Eq. (actuatingstiffness)",
        0,
        math.pi / 2,
        lo_open=True,
        section="material",
        doc="tube natural curvature",
    )
    d: float = _p(
        0.1,
        "N m s/rad",
        "Eq. (pccdamping)",
        0,
        section="material",
        doc="mean local damping coefficient",
    )
    # -- flow --------------------------------------------------------------------
    rho_f: float = _p(
        998.0, "kg/m^3", "Eq. (l)", 0, lo_open=True, section="flow", doc="fluid density"
    )
    U: float = _p(0.2, "m/s", "Eq. (l)", 0, lo_open=True, section="flow", doc="free-stream speed")
    drag_ratio: float = _p(
        0.5,
        "",
        "Eq. (forcedistribution)",
        0,
        section="flow",
        doc="drag per unit lift in the force distribution",
    )
    # -- lift fits ---------------------------------------------------------------
    F_theta: float = _p(
        0.7244,
        "N/rad",
        "Eq. (flexpanded)",
        0,
        lo_open=True,
        section="lift_fit",
        doc="lift fit, theta coefficient",
    )
    F_alpha: float = _p(
        1.126, "N/rad", "Eq. (flexpanded)", section="lift_fit", doc="lift fit, alpha coefficient"
    )
    F_0: float = _p(-0.1407, "N", "Eq. (flexpanded)", section="lift_fit", doc="lift fit, constant")
    tau_theta: float = _p(
        -2.31e-2,
        "N m/rad",
        "Eq. (tlexpanded)",
        section="lift_fit",
        doc="torque fit, theta coefficient",
    )
    tau_alpha: float = _p(
        -1.61e-2,
        "N m/rad",
        "Eq. (tlexpanded)",
        section="lift_fit",
        doc="torque fit, alpha coefficient",
    )
    tau_0: float = _p(
        1.54e-2, "N m", "Eq. (tlexpanded)", section="lift_fit", doc="torque fit, constant"
    )
    # -- actuator and limits -----------------------------------------------------
    tau_p: float = _p(
        1.0,
        "s",
        "Eq. (pressure)",
        0,
        lo_open=True,
        section="actuator",
        doc="pressure time constant",
    )
    P_min: float = _p(
        0.0, "Pa", "Table I, Sec. III-A", 0, section="actuator", doc="lowest pressure"
    )
    P_max: float = _p(
        80e3,
        "Pa",
        "Table I, Sec. III-A",
        0,
        lo_open=True,
        section="actuator",
        doc="highest pressure",
    )
    # -- control -----------------------------------------------------------------
    kp: float = _p(5e5, "Pa/rad", "Sec. III-B", 0, section="control", doc="PI proportional gain")
    ki: float = _p(5e5, "Pa/(rad s)", "Sec. III-B", 0, section="control", doc="PI integral gain")
    kt: float = _p(
        1.0,
        "1/s",
        "wingctl (anti-windup)",
        0,
        section="control",
        doc="back-calculation tracking gain",
    )
    F_ref: float = _p(0.2, "N", "Sec. III-B", section="control", doc="design lift reference")
    P_hold: float = _p(
        53582.0,
        "Pa",
        "Sec. III-B",
        0,
        section="control",
        doc="pressure of the uncontrolled comparison",
    )
    # -- observer ----------------------------------------------------------------
    Q_diag: tuple[float, float, float] = _p(
        (1e-2, 1e-2, 1.0),
        "rad^2/s, rad^2/s^3, rad^2/s",
        "Sec. III-A",
        0,
        kind="poly",
        length=3,
        section="observer",
        doc="EKF process noise covariance diagonal",
    )
    R: float = _p(
        1e-6,
        "rad^2 s",
        "Sec. III-A",
        0,
        lo_open=True,
        section="observer",
        doc="EKF measurement noise covariance",
    )

    # -------------------------------------------------------------------------------
    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, _check_field(f, getattr(self, f.name)))
        self._check_consistency()

    def _check_consistency(self) -> None:
        if not self.P_max > self.P_min:
            raise ParameterError(
                f"P_max = {self.P_max!r} Pa must be greater than P_min = {self.P_min!r} Pa"
            )
        s = np.linspace(0.0, 1.0, 201)
        if np.any(np.polyval(self.h_poly, s) <= 0.0):
            raise ParameterError(
                f"h_poly = {self.h_poly!r} gives a non-positive half-thickness h(s) on "
                "s in [0, 1]; the valid range is h(s) > 0 m on the whole tail"
            )
        P = np.linspace(self.P_min, self.P_max, 201)
        if np.any(np.polyval(self.I_t_poly, P) <= 0.0):
            raise ParameterError(
                f"I_t_poly = {self.I_t_poly!r} gives a non-positive tube second moment "
                f"I_t(P) on [P_min, P_max] = [{self.P_min}, {self.P_max}] Pa; valid: > 0 m^4"
            )
        if not self.k > 0.0:
            raise ParameterError(
                f"the tail stiffness k = {self.k:.4g} N m/rad computed from w, h_poly, r, "
                "n_tubes, E_w and L_T must be > 0 (the tube holes are larger than the tail)"
            )
        # Linear torque fit: the equilibrium is unique only if the total
        # stiffness k + n k_a(P) + tau_theta stays positive.
        from .physics.stiffness import tube_stiffness

        ka = tube_stiffness(P, self)
        stiff = self.k + self.n_tubes * ka + self.tau_theta
        if np.any(stiff <= 0.0):
            raise ParameterError(
                f"tau_theta = {self.tau_theta!r} N m/rad makes the total stiffness "
                "k + n_tubes*k_a(P) + tau_theta non-positive on the pressure range; "
                f"valid: tau_theta > {-(self.k + self.n_tubes * ka.min()):.4g} N m/rad"
            )

    # -- derived constants (cheap, computed on demand) -----------------------------------
    @property
    def k(self) -> float:
        """Tail stiffness k, N m/rad (Eq. wingstiffness); see
        :func:`wingctl.physics.stiffness.tail_stiffness`."""
        from .physics.stiffness import tail_stiffness

        return tail_stiffness(self)

    @property
    def Q(self) -> np.ndarray:
        """EKF process-noise covariance, the 3x3 diagonal matrix of ``Q_diag``."""
        return np.diag(np.asarray(self.Q_diag, dtype=float))

    # -- convenience --------------------------------------------------------------------
    def replace(self, **changes: Any) -> WingParams:
        """Return a copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    @classmethod
    def describe(cls) -> list[dict[str, Any]]:
        """Table of every field: name, default, unit, source, range, section, doc."""
        out = []
        default = cls()
        for f in dataclasses.fields(cls):
            m = f.metadata
            out.append(
                dict(
                    name=f.name,
                    value=getattr(default, f.name),
                    unit=m["unit"],
                    source=m["source"],
                    range=_range_text(m),
                    section=m["section"],
                    doc=m["doc"],
                )
            )
        return out

    # -- TOML ---------------------------------------------------------------------------
    def to_toml(self, path: str | Path | None = None) -> str:
        """Write the parameters as a commented TOML document.

        Parameters
        ----------
        path : str or Path, optional
            File to write.  The text is returned in any case.

        Returns
        -------
        str
            The TOML text: a ``name`` key and one table per section
            (``[geometry]``, ``[material]``, ...), each key commented with its
            unit and source.
        """
        lines = [
            "# wingctl wing configuration (SI units, angles in rad).",
            "# Generated by WingParams.to_toml; read back with WingParams.from_toml.",
            f"name = {_toml_value(self.name)}",
        ]
        section = None
        for f in dataclasses.fields(self):
            m = f.metadata
            if not m["section"]:
                continue
            if m["section"] != section:
                section = m["section"]
                lines += ["", f"[{section}]"]
            unit = f" [{m['unit']}]" if m["unit"] else ""
            lines.append(
                f"{f.name} = {_toml_value(getattr(self, f.name))}"
                f"  # {m['doc']}{unit}; {m['source']}"
            )
        text = "\n".join(lines) + "\n"
        if path is not None:
            Path(path).write_text(text, encoding="utf-8")
        return text

    @classmethod
    def from_toml(cls, path: str | Path) -> WingParams:
        """Read parameters from a TOML file; missing keys keep the paper's values.

        Keys may sit in their section tables (as :meth:`to_toml` writes them) or
        at the top level.  Unknown keys, wrong types and out-of-range values
        raise :class:`ParameterError` naming the key (and the file).
        """
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise ParameterError(f"configuration file not found: {path}") from None
        except tomllib.TOMLDecodeError as exc:
            raise ParameterError(f"{path}: malformed TOML: {exc}") from None
        return cls.from_dict(data, source=str(path))

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str = "configuration") -> WingParams:
        """Build from a (possibly sectioned) mapping, as read from TOML."""
        fields = {f.name: f for f in dataclasses.fields(cls)}
        sections = {f.metadata["section"] for f in fields.values()} - {""}
        flat: dict[str, Any] = {}

        def put(key: str, value: Any, where: str) -> None:
            if key not in fields:
                raise ParameterError(
                    f"{source}: unknown key {where}{key!r}; valid keys: {', '.join(fields)}"
                )
            if key in flat:
                raise ParameterError(f"{source}: key {key!r} given twice")
            want = fields[key].metadata["section"]
            if where and want != where.rstrip("."):
                raise ParameterError(
                    f"{source}: key {key!r} belongs in [{want}], not [{where.rstrip('.')}]"
                )
            flat[key] = value

        for key, value in data.items():
            if isinstance(value, dict):
                if key not in sections:
                    raise ParameterError(
                        f"{source}: unknown section [{key}]; valid sections: "
                        f"{', '.join(sorted(sections))}"
                    )
                for sub, subval in value.items():
                    put(sub, subval, f"{key}.")
            else:
                put(key, value, "")
        try:
            return cls(**flat)
        except ParameterError as exc:
            raise ParameterError(f"{source}: {exc}") from None


# ----------------------------------------------------------------------------------------
def _range_text(m: dict[str, Any]) -> str:
    lo, hi = m["lo"], m["hi"]
    if lo == -_INF and hi == _INF:
        return "any finite value"
    lo_b = "(" if m["lo_open"] or lo == -_INF else "["
    hi_b = ")" if m["hi_open"] or hi == _INF else "]"
    fmt = lambda v: "inf" if v == _INF else ("-inf" if v == -_INF else f"{v:g}")  # noqa: E731
    return f"{lo_b}{fmt(lo)}, {fmt(hi)}{hi_b}"


def _check_real(name: str, value: Any, m: dict[str, Any]) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    unit = f" {m['unit']}" if m["unit"] else ""
    if not math.isfinite(v):
        raise ParameterError(
            f"{name} = {value!r}{unit} is not finite; valid range {_range_text(m)}"
        )
    lo, hi = m["lo"], m["hi"]
    bad = v < lo or (m["lo_open"] and v == lo) or v > hi or (m["hi_open"] and v == hi)
    if bad:
        raise ParameterError(
            f"{name} = {value!r}{unit} is outside its valid range {_range_text(m)}{unit}"
        )
    return v


def _check_field(f: dataclasses.Field, value: Any) -> Any:
    m = f.metadata
    kind = m["kind"]
    if kind == "str":
        if not isinstance(value, str):
            raise ParameterError(f"{f.name} must be a string, got {value!r}")
        return value
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise ParameterError(f"{f.name} must be an integer, got {value!r}")
        _check_real(f.name, value, m)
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
        return tuple(_check_real(f"{f.name}[{i}]", v, m) for i, v in enumerate(value))
    return _check_real(f.name, value, m)


def _toml_value(v: Any) -> str:
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, tuple | list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} as TOML")


#: The paper's wing (every default of :class:`WingParams`).
PAPER = WingParams()
