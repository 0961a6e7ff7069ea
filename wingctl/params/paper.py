"""The paper's test scenarios and the numbers it reports.

Values are the paper's.  Where the paper gives no timing, the schedule times
are wingctl's choice and are marked as such.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "OBSERVER_TEST",
    "PAPER_RESULTS",
    "STEP_TEST",
    "ObserverTestSpec",
    "PaperResult",
    "StepSpec",
]


@dataclass(frozen=True)
class ObserverTestSpec:
    """The EKF test of Sec. III-A (Fig. 7).

    Attributes
    ----------
    P_cmd_schedule : tuple of (t, value)
        Pressure command steps, (s, Pa): 0 -> 80 -> 20 -> 60 kPa (paper);
        switching times 10, 30, 50 s (wingctl: each pressure transient, 5
        tau_p, settles before the next change).
    alpha_schedule : tuple of (t, value)
        Angle-of-attack steps, (s, rad): 0 -> 0.26 -> 0.13 rad (paper) at
        20 and 60 s (wingctl: never during a pressure transient, so each
        estimate change can be attributed).
    duration : float
        s (wingctl: 80 s, the length of the paper's experiments).
    theta0, P0 : float
        Plant initial curvature (0.279 rad) and pressure (0 Pa) (paper).
    theta_hat0, alpha_hat0 : float
        Observer initial estimates, 0.3 rad and 0.1 rad (paper); the rate
        estimate starts at 0.
    """

    P_cmd_schedule: tuple[tuple[float, float], ...] = (
        (0.0, 0.0),
        (10.0, 80e3),
        (30.0, 20e3),
        (50.0, 60e3),
    )
    alpha_schedule: tuple[tuple[float, float], ...] = ((0.0, 0.0), (20.0, 0.26), (60.0, 0.13))
    duration: float = 80.0
    theta0: float = 0.279
    P0: float = 0.0
    theta_hat0: float = 0.3
    alpha_hat0: float = 0.1


@dataclass(frozen=True)
class StepSpec:
    """The +-5 deg steps of Sec. III-B (Fig. 8).

    Attributes
    ----------
    alpha_schedule : tuple of (t, value)
        (s, rad): 0 -> +0.0872 -> -0.0872 -> 0 rad (paper's +-5 deg); times 5,
        25 and 45 s (wingctl).
    duration : float
        s (wingctl).
    """

    alpha_schedule: tuple[tuple[float, float], ...] = (
        (0.0, 0.0),
        (5.0, 0.0872),
        (25.0, -0.0872),
        (45.0, 0.0),
    )
    duration: float = 60.0


@dataclass(frozen=True)
class PaperResult:
    """A number the paper states: ``printed`` exactly as printed, its unit and source."""

    name: str
    printed: str
    unit: str
    source: str

    @property
    def value(self) -> float:
        return float(self.printed)


OBSERVER_TEST = ObserverTestSpec()
STEP_TEST = StepSpec()

_TABLE_I_THETA = ("0.3013", "0.2969", "0.3036", "0.6288", "0.6272", "0.6280")

#: Every number the paper reports as a result (not an input).
PAPER_RESULTS: tuple[PaperResult, ...] = (
    PaperResult("k", "0.0834", "N m/rad", "Eq. (wingstiffness)"),
    PaperResult("k_a P^3 coefficient", "5.922e-16", "N m/(rad Pa^3)", "Eq. (tubestiffness)"),
    PaperResult("k_a P^2 coefficient", "-2.962e-11", "N m/(rad Pa^2)", "Eq. (tubestiffness)"),
    PaperResult("k_a P coefficient", "6.019e-7", "N m/(rad Pa)", "Eq. (tubestiffness)"),
    PaperResult("k_a constant", "3.107e-2", "N m/rad", "Eq. (tubestiffness)"),
    *(
        PaperResult(f"Table I row {i + 1} theta", th, "rad", "Table I")
        for i, th in enumerate(_TABLE_I_THETA)
    ),
    PaperResult("lift fit theta coefficient", "0.7244", "N/rad", "Eq. (flexpanded)"),
    PaperResult("lift fit alpha coefficient", "1.126", "N/rad", "Eq. (flexpanded)"),
    PaperResult("lift fit constant", "-0.1407", "N", "Eq. (flexpanded)"),
    PaperResult("torque fit theta coefficient", "-2.31e-2", "N m/rad", "Eq. (tlexpanded)"),
    PaperResult("torque fit alpha coefficient", "-1.61e-2", "N m/rad", "Eq. (tlexpanded)"),
    PaperResult("torque fit constant", "1.54e-2", "N m", "Eq. (tlexpanded)"),
    PaperResult("actuator time to 99 % of command", "5", "s", "Sec. II-E"),
    PaperResult("lift at 53582 Pa, alpha = 0", "0.2", "N", "Sec. III-B"),
    PaperResult("model theta RMSE vs experiments", "0.0339", "rad", "Sec. II-G"),
    PaperResult("model lift RMSE vs experiments", "0.0515", "N", "Sec. II-G"),
    PaperResult("observer: alpha_hat after step to 0.26 rad", "0.26", "rad", "Sec. III-A"),
    PaperResult("observer: alpha_hat after step to 0.13 rad", "0.13", "rad", "Sec. III-A"),
    PaperResult("steps: controlled lift at +5 deg", "0.2", "N", "Sec. III-B, Fig. 8"),
    PaperResult("steps: controlled lift at -5 deg", "0.2", "N", "Sec. III-B, Fig. 8"),
    PaperResult("gusts: controlled lift RMSE", "0.0734", "N", "Sec. III-B"),
    PaperResult("gusts: uncontrolled lift RMSE", "0.1103", "N", "Sec. III-B"),
)
