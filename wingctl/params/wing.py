"""Every constant of the paper's wing, in one frozen, validated dataclass.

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
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from . import bounds as B
from .validation import ParameterError, check_consistency, check_field, param, range_text

__all__ = ["PAPER", "ParameterError", "WingParams", "field_range"]


@dataclass(frozen=True)
class WingParams:
    """Physical constants, limits and design gains of a soft morphing wing.

    The defaults are the paper's wing.  All quantities are SI; angles are in
    radians.  Construct with keyword arguments to describe another wing, or
    read a TOML file with :meth:`from_toml`.  Invalid values raise
    :class:`ParameterError` (a :class:`ValueError`) naming the field and its
    valid range.

    Every number has a finite valid range, wide enough for any real soft wing,
    narrow enough to refuse values far outside physical sense (``E_w = 1e300``)
    by name: "Valid ..." below and :meth:`describe` give each bound and why.
    Conditions across fields (P_min < P_max, h(s) > 0, ...) are checked after.

    Attributes
    ----------
    name : str
        Name of the configuration (shown on reports).
    L_R : float
        Length of the rigid nose, m (Sec. II-A).  Valid (0, 10] m, as ``L_T``
        and ``w``: 50 times the paper's chord; no soft wing that size holds
        its shape.
    L_T : float
        Length of the soft tail, m (Sec. II-A, Eq. forwardkinematics).
        Valid (0, 10] m.
    w : float
        Width (span) of the wing, m (Sec. II-A).  Valid (0, 10] m.
    h_poly : tuple of 3 float
        Half-thickness h(s) = h2 s^2 + h1 s + h0 of the tail, m, with s in
        [0, 1] the normalised arc length (Eq. h(s)equation).  Each coefficient
        valid in [-1, 1] m: h(s) < 3 m, a third of the longest tail.
    r : float
        Mean radius of one hydraulic tube, m (Eq. wingstiffness).  Valid
        (0, 1] m: a tube wider than 2 m fits no tail.
    n_tubes : int
        Number of hydraulic tubes (Sec. II-A: two).  Multiplies both the
        hole subtracted in Eq. (wingstiffness) and the tube stiffness
        K_a of Eq. (actuatingstiffness); Table I's tau_l column needs the
        factor (see docs/paper-notes.md).  Valid [1, 100].
    rho : float
        Density of the silicone (Ecoflex 00-30), kg/m^3 (Eq. massdistribution).
        Valid (0, 23000] kg/m^3: osmium, the densest solid, is 22 590.
    E_w : float
        Young's modulus of the silicone, lambda_w, Pa (Eq. wingstiffness).
        Valid (0, 1e10] Pa, as ``E_t``: above every elastomer (1e4 to 1e7 Pa)
        and unfilled polymer (nylon 2 to 4 GPa); stiffer is a rigid wing.
    E_t : float
        Young's modulus of the tube rubber, lambda_t, Pa (Eq. tubestiffness).
        Valid (0, 1e10] Pa.
    I_t_poly : tuple of 4 float
        Second moment of area of one tube versus pressure, I_t(P) in m^4
        with P in Pa, cubic, highest power first (Eq. stiffnesspressure).
        Must be positive and increasing on [P_min, P_max] (the tubes
        stiffen with pressure).  Each coefficient valid in [-1, 1] m^4/Pa^k,
        a magnitude bound against overflow (a 1 m radius rod has 0.79 m^4).
    theta_nat : float
        Natural curvature angle of the tubes, rad (Eq. actuatingstiffness:
        pi/4).  Valid (0, pi/2] rad, the tail's curvature range.
    d : float
        Mean local damping coefficient, N m s/rad (Eq. pccdamping); the
        modal damping is d/2.  Valid [0, 1e4] N m s/rad: 1e5 times the
        paper's, a relaxation time d/k of 1.2e5 s with the paper's k.
    rho_f : float
        Density of the fluid (water), kg/m^3 (Eq. l).  Valid (0, 20000]
        kg/m^3: mercury, the densest liquid, is 13 534 (air 1.2).
    U : float
        Free-stream flow speed, m/s (Eq. l).  Valid (0, 100] m/s: beyond any
        soft-wing vehicle; in water, hydrofoils cavitate far below this.
    drag_ratio : float
        Drag per unit lift in the force distribution, dimensionless
        (Eq. forcedistribution: |F_l/2|, i.e. 0.5).  Valid [0, 10]: ten times
        more drag than lift is a bluff body, not a wing.
    F_theta, F_alpha, F_0 : float
        Linear lift fit F_l = F_theta*theta + F_alpha*alpha + F_0 in N/rad,
        N/rad and N (Eq. flexpanded).  Valid magnitude 1e9 (F_theta > 0):
        the lift slope 2 pi q S of a 10 m by 10 m wing in water at 56 m/s.
    tau_theta, tau_alpha, tau_0 : float
        Linear lift-torque fit tau_l = tau_theta*theta + tau_alpha*alpha +
        tau_0 in N m/rad, N m/rad and N m (Eq. tlexpanded).  Valid magnitude
        1e10: the lift bound on the 10 m longest tail.
    tau_p : float
        Time constant of the pressure actuator, s (Eq. pressure).  Valid
        (0, 1e4] s: an actuator slower than about three hours rejects no gust.
    P_min, P_max : float
        Pressure limits, Pa: the range of the experiments (Table I,
        Sec. III-A: 0 to 80 kPa).  The controller saturates its command here.
        Valid [0, 1e8] Pa (gauge), as ``P_hold``: above industrial hydraulics
        (about 70 MPa); soft actuators burst far below.
    kp : float
        Proportional gain of the curvature PI controller, Pa/rad (Sec. III-B).
        Valid [0, 1e12] Pa/rad: it spans the 1e8 Pa pressure bound on 0.1
        mrad of curvature error; a larger one only saturates.
    ki : float
        Integral gain of the curvature PI controller, Pa/(rad s) (Sec. III-B).
        Valid [0, 1e12] Pa/(rad s), as ``kp`` over a 1 s integration.
    kt : float
        Back-calculation (anti-windup) tracking gain, 1/s.  Not in the paper;
        the default 1/tau_p re-aligns the integrator at the actuator's speed.
        Valid [0, 1e6] 1/s: a tracking time of 1 microsecond or longer.
    F_ref : float
        Design lift reference, N (Sec. III-B: 0.2 N).  Valid [-1e9, 1e9] N.
    P_hold : float
        Constant pressure of the uncontrolled comparison wing, Pa
        (Sec. III-B: 53582 Pa, "known from experiments").  Valid [0, 1e8] Pa
        and inside [P_min, P_max].
    Q_diag : tuple of 3 float
        Diagonal of the EKF process-noise covariance for [theta, theta_dot,
        alpha], in rad^2/s, rad^2/s^3 and rad^2/s (Eq. P, Sec. III-A).  Each
        valid in [0, 1e10]: 100 times the top of the range searched by
        :mod:`wingctl.observers.tuning` (Q_22 up to 1e8).
    R : float
        EKF measurement-noise covariance of the e-skin, rad^2 s (Sec. III-A).
        Valid (0, 1e4] rad^2 s: R = sigma^2/f_s of a noise std of pi rad (a
        half turn) sampled at 1 mHz is 9.9e3 rad^2 s.
    T_alpha : float
        Leak time constant of the observer's disturbance model, s:
        alpha' = -alpha / T_alpha (docs/paper-notes.md L8).  The default inf is
        the paper's random walk alpha' = 0 (Eq. extendedstate).  A finite leak
        trades a steady estimation bias for much wider margins at the e-skin.
        Not in the paper.  Valid (0, 1e6] s or inf: 1e6 s is no leak on any
        gust time scale.
    hydro : {"quasi-steady", "unsteady"}
        Hydrodynamics of the wing.  "quasi-steady" is the paper's model (the
        lift and torque follow theta and alpha at once; no added mass).
        "unsteady" adds the water's added mass and damping and lags the
        circulatory lift (Wagner, Küssner); see :mod:`wingctl.model.hydro`
        and docs/paper-notes.md, H1-H8.  Not in the paper.
    gust_lift : {"kussner", "wagner"}
        Which lag the alpha disturbance gets with ``hydro="unsteady"``:
        Küssner's function (a gust convected over the chord; Sears & Sparks
        1941) or Wagner's (a uniform change of flow direction, such as the
        flume rotating the wing; R. T. Jones 1938).
    span_factor : float
        Finite-span factor on the added-mass (acyclic) terms, in (0, 1];
        1 is strip theory.  About 0.44 for a rigid rectangular plate of this
        wing's aspect ratio w/c = 0.62 in heave (DNV-RP-H103, Table A-2); see
        docs/paper-notes.md, H6.  Valid (0, 1]: a finite span only removes added
        mass from the two-dimensional (strip) value.
    """

    # fmt: off
    name: str = param("paper wing", "", "", kind="str", doc="configuration name")
    # -- geometry ------------------------------------------------------------------------
    L_R: float = param(0.0785, "m", "Sec. II-A", 0, B.LENGTH_MAX, lo_open=True,
                       section="geometry", doc="rigid nose length", why=B.WHY_LENGTH)
    L_T: float = param(0.1165, "m", "Sec. II-A", 0, B.LENGTH_MAX, lo_open=True,
                       section="geometry", doc="soft tail length", why=B.WHY_LENGTH)
    w: float = param(0.12, "m", "Sec. II-A", 0, B.LENGTH_MAX, lo_open=True, section="geometry",
                     doc="wing width (span)", why=B.WHY_LENGTH)
    h_poly: tuple[float, float, float] = param(
        (-1.362e-2, -5.626e-4, 1.419e-2), "m", "Eq. (h(s)equation)", -1.0, 1.0, kind="poly",
        length=3, section="geometry", doc="half-thickness h(s), highest power first",
        why="keeps h(s) below 3 m; h(s) > 0 is checked separately")
    r: float = param(0.0075, "m", "Eq. (wingstiffness)", 0, 1.0, lo_open=True,
                     section="geometry", doc="tube mean radius",
                     why="a tube wider than 2 m fits no tail")
    n_tubes: int = param(2, "", "Sec. II-A, Table I", 1, 100, kind="int", section="geometry",
                         doc="number of hydraulic tubes", why="a generous count")
    # -- material ------------------------------------------------------------------------
    rho: float = param(1064.6, "kg/m^3", "Eq. (massdistribution)", 0, 23e3, lo_open=True,
                       section="material", doc="silicone density",
                       why="osmium, the densest solid, is 22 590 kg/m^3")
    E_w: float = param(100e3, "Pa", "Eq. (wingstiffness)", 0, B.MODULUS_MAX, lo_open=True,
                       section="material", doc="silicone Young's modulus lambda_w",
                       why=B.WHY_MODULUS)
    E_t: float = param(1.7e6, "Pa", "Eq. (tubestiffness)", 0, B.MODULUS_MAX, lo_open=True,
                       section="material", doc="tube Young's modulus lambda_t",
                       why=B.WHY_MODULUS)
    I_t_poly: tuple[float, float, float, float] = param(
        (4.058e-23, -2.030e-18, 4.125e-14, 2.129e-9), "m^4 (P in Pa)",
        "Eq. (stiffnesspressure)", -1.0, 1.0, kind="poly", length=4, section="material",
        doc="tube second moment of area I_t(P), highest power first",
        why="a magnitude bound against overflow; I_t(P) > 0 and increasing is checked "
        "separately")
    theta_nat: float = param(math.pi / 4, "rad", "Eq. (actuatingstiffness)", 0, math.pi / 2,
                             lo_open=True, section="material", doc="tube natural curvature",
                             why="the tail's curvature range")
    d: float = param(0.1, "N m s/rad", "Eq. (pccdamping)", 0, 1e4, section="material",
                     doc="mean local damping coefficient",
                     why="1e5 times the paper's: a relaxation time d/k of 1.2e5 s")
    # -- flow ----------------------------------------------------------------------------
    rho_f: float = param(998.0, "kg/m^3", "Eq. (l)", 0, 20e3, lo_open=True, section="flow",
                         doc="fluid density",
                         why="mercury, the densest liquid, is 13 534 kg/m^3")
    U: float = param(0.2, "m/s", "Eq. (l)", 0, 100.0, lo_open=True, section="flow",
                     doc="free-stream speed",
                     why="beyond any soft-wing vehicle; hydrofoils cavitate far below")
    drag_ratio: float = param(0.5, "", "Eq. (forcedistribution)", 0, 10.0, section="flow",
                              doc="drag per unit lift in the force distribution",
                              why="more drag than ten times the lift is no wing")
    # -- lift fits -----------------------------------------------------------------------
    F_theta: float = param(0.7244, "N/rad", "Eq. (flexpanded)", 0, B.FORCE_MAX, lo_open=True,
                           section="lift_fit", doc="lift fit, theta coefficient",
                           why=B.WHY_FORCE)
    F_alpha: float = param(1.126, "N/rad", "Eq. (flexpanded)", -B.FORCE_MAX, B.FORCE_MAX,
                           section="lift_fit", doc="lift fit, alpha coefficient",
                           why=B.WHY_FORCE)
    F_0: float = param(-0.1407, "N", "Eq. (flexpanded)", -B.FORCE_MAX, B.FORCE_MAX,
                       section="lift_fit", doc="lift fit, constant", why=B.WHY_FORCE)
    tau_theta: float = param(-2.31e-2, "N m/rad", "Eq. (tlexpanded)", -B.TORQUE_MAX,
                             B.TORQUE_MAX, section="lift_fit",
                             doc="torque fit, theta coefficient", why=B.WHY_TORQUE)
    tau_alpha: float = param(-1.61e-2, "N m/rad", "Eq. (tlexpanded)", -B.TORQUE_MAX,
                             B.TORQUE_MAX, section="lift_fit",
                             doc="torque fit, alpha coefficient", why=B.WHY_TORQUE)
    tau_0: float = param(1.54e-2, "N m", "Eq. (tlexpanded)", -B.TORQUE_MAX, B.TORQUE_MAX,
                         section="lift_fit", doc="torque fit, constant", why=B.WHY_TORQUE)
    # -- actuator and limits -------------------------------------------------------------
    tau_p: float = param(1.0, "s", "Eq. (pressure)", 0, 1e4, lo_open=True, section="actuator",
                         doc="pressure time constant",
                         why="an actuator slower than about three hours rejects no gust")
    P_min: float = param(0.0, "Pa", "Table I, Sec. III-A", 0, B.PRESSURE_MAX,
                         section="actuator", doc="lowest pressure", why=B.WHY_PRESSURE)
    P_max: float = param(80e3, "Pa", "Table I, Sec. III-A", 0, B.PRESSURE_MAX, lo_open=True,
                         section="actuator", doc="highest pressure", why=B.WHY_PRESSURE)
    # -- control -------------------------------------------------------------------------
    kp: float = param(5e5, "Pa/rad", "Sec. III-B", 0, B.GAIN_MAX, section="control",
                      doc="PI proportional gain", why=B.WHY_GAIN)
    ki: float = param(5e5, "Pa/(rad s)", "Sec. III-B", 0, B.GAIN_MAX, section="control",
                      doc="PI integral gain", why=B.WHY_GAIN + " (over a 1 s integration)")
    kt: float = param(1.0, "1/s", "wingctl (anti-windup)", 0, 1e6, section="control",
                      doc="back-calculation tracking gain",
                      why="a tracking time of 1 microsecond or longer")
    F_ref: float = param(0.2, "N", "Sec. III-B", -B.FORCE_MAX, B.FORCE_MAX, section="control",
                         doc="design lift reference", why="the lift fit's bound")
    P_hold: float = param(53582.0, "Pa", "Sec. III-B", 0, B.PRESSURE_MAX, section="control",
                          doc="pressure of the uncontrolled comparison",
                          why=B.WHY_PRESSURE + "; inside [P_min, P_max] as well")
    # -- observer ------------------------------------------------------------------------
    Q_diag: tuple[float, float, float] = param(
        (1e-2, 1e-2, 1.0), "rad^2/s, rad^2/s^3, rad^2/s", "Sec. III-A", 0, 1e10, kind="poly",
        length=3, section="observer", doc="EKF process noise covariance diagonal",
        why="100 times the top of the tuning module's search range (Q_22 up to 1e8)")
    R: float = param(1e-6, "rad^2 s", "Sec. III-A", 0, 1e4, lo_open=True, section="observer",
                     doc="EKF measurement noise covariance",
                     why="sigma^2/f_s of a noise std of pi rad sampled at 1 mHz is 9.9e3")
    T_alpha: float = param(math.inf, "s", "wingctl (the paper: inf, alpha' = 0)", 0, 1e6,
                           lo_open=True, inf_ok=True, section="observer",
                           doc="leak time constant of the observer's alpha model",
                           why="1e6 s (11 days) is no leak on any gust time scale; inf is "
                           "the paper's random walk")
    # -- hydrodynamics (not in the paper: docs/paper-notes.md, H1-H8) ----------------------
    hydro: str = param("quasi-steady", "", "wingctl (the paper: quasi-steady)", kind="choice",
                       choices=("quasi-steady", "unsteady"), section="hydrodynamics",
                       doc="hydrodynamics: quasi-steady (paper) or unsteady")
    gust_lift: str = param("kussner", "", "Sears & Sparks 1941; R. T. Jones 1938",
                           kind="choice", choices=("kussner", "wagner"), section="hydrodynamics",
                           doc="lag of the alpha disturbance: convected gust or rotation")
    span_factor: float = param(1.0, "", "strip theory; DNV-RP-H103 Table A-2", 0, 1,
                               lo_open=True, section="hydrodynamics",
                               doc="finite-span factor on the added mass",
                               why="a finite span only removes added mass from the strip value")
    # fmt: on

    # -------------------------------------------------------------------------------
    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, check_field(f, getattr(self, f.name)))
        check_consistency(self)

    # -- derived constants (cheap, computed on demand) -----------------------------------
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
        """Table of every field: name, default, unit, source, range, why, section, doc.

        ``range`` is the valid interval as text and ``why`` the reason for its
        bounds (empty for the name).
        """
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
                    range=range_text(m),
                    why=m["why"],
                    section=m["section"],
                    doc=m["doc"],
                )
            )
        return out

    # -- TOML (see wingctl.params.toml) -------------------------------------------------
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
        from .toml import params_to_toml

        text = params_to_toml(self)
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
        from .toml import params_from_toml

        return params_from_toml(cls, path)

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str = "configuration") -> WingParams:
        """Build from a (possibly sectioned) mapping, as read from TOML."""
        from .toml import params_from_dict

        return params_from_dict(cls, data, source)


# ----------------------------------------------------------------------------------------


#: The paper's wing (every default of :class:`WingParams`).
PAPER = WingParams()


def field_range(name: str) -> dict[str, Any]:
    """``unit``, ``lo``, ``hi``, ``lo_open`` and ``hi_open`` of a WingParams field, from its
    metadata (every option or fit parameter tied to a field takes its range from here).

    Raises
    ------
    ParameterError
        ``name`` is not a WingParams field.
    """
    fields = {f.name: f for f in dataclasses.fields(WingParams)}
    if name not in fields:
        raise ParameterError(f"{name!r} is not a WingParams field")
    m = fields[name].metadata
    return {k: m[k] for k in ("unit", "lo", "hi", "lo_open", "hi_open")}
