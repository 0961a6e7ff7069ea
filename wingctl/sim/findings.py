"""What a run's checks look at, and the lift-reference saturation check.

Every block declares its own run checks (:attr:`wingctl.blocks.base.BlockModel.checks`).
After a simulation each check receives a :class:`BlockView` of the run: the
block's own states, inputs and outputs by its own names, and any signal of the
loop by name (loop inputs and block outputs), so a check never indexes a
response by position.

:func:`saturation_check` belongs to the lift inversion.  The steady lift the
wing can reach at the true angle of attack is [F(P_min, alpha), F(P_max,
alpha)]; where the reference lies outside it the controller *must* saturate:
the pressure command sits at a limit, the lift misses the reference, and the
integrator rests on the back-calculation path (docs/paper-notes.md N14, N21).
A :class:`~wingctl.errors.SaturationWarning` gives the time intervals, the alpha
reached against the range in which F_ref can be held and the largest lift error
there; the response keeps the full :class:`SaturationReport`.  Transient
saturation while the reference is reachable is normal control action: it is
reported but not warned about.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..blocks.base import Finding
from ..errors import SaturationWarning

__all__ = ["BlockView", "SaturationReport", "saturation_check"]


@dataclass
class BlockView:
    """One block's view of a finished run.

    Attributes
    ----------
    model : BlockModel
        The block's definition (its ``config`` holds its WingParams).
    t : ndarray
        Times, s.
    states, inputs, outputs : dict of str to ndarray
        The block's own signals by their own names (inputs NaN where dropped).
    loop_signals : dict of str to ndarray
        Every named signal of the loop: loop inputs and block outputs.
    """

    model: object
    t: np.ndarray
    states: dict
    inputs: dict
    outputs: dict
    loop_signals: dict

    def signal(self, name: str) -> np.ndarray | None:
        """A loop signal by name (None if the loop has none of that name): a loop input or
        output, a block output of a unique name, or ``"block.signal"``."""
        return self.loop_signals[name] if name in self.loop_signals else None


def _sample_weights(t: np.ndarray) -> np.ndarray:
    """Time each sample stands for, s: half its two gaps (half its one gap at an end)."""
    w = np.zeros_like(t)
    if t.size >= 2:
        d = np.diff(t)
        w[0], w[-1] = d[0] / 2, d[-1] / 2
        w[1:-1] = (d[:-1] + d[1:]) / 2
    return w


def _runs(t: np.ndarray, w: np.ndarray, mask: np.ndarray) -> tuple[list, float]:
    """Contiguous runs of True in mask as (first time, last time), and the time they cover,
    s (the samples' weights ``w``, :func:`_sample_weights`)."""
    if not mask.any():
        return [], 0.0
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    runs = [(float(t[a]), float(t[b - 1])) for a, b in zip(edges[::2], edges[1::2], strict=True)]
    return runs, float(np.sum(w[mask]))


def _fmt_intervals(iv: list[tuple[float, float]], most: int = 4) -> str:
    text = ", ".join(f"{a:.3g}-{b:.3g} s" for a, b in iv[:most])
    return text + (f" and {len(iv) - most} more" if len(iv) > most else "")


@dataclass
class SaturationReport:
    """Where a closed-loop run could not hold its lift reference.

    Attributes
    ----------
    unreachable : list of (float, float)
        Time intervals, s, where F_ref lay outside the steady lift reachable
        at the true alpha with P in [P_min, P_max].
    unreachable_time : float
        Their total length, s.
    saturated : list of (float, float)
        Time intervals, s, with the pressure command at P_min or P_max.
    saturated_time : float
        Their total length, s.
    alpha_range : (float, float) or None
        Smallest and largest alpha, rad, while the reference was unreachable.
    rejection_range : (float, float) or None
        Alpha range, rad, in which F_ref can be held in steady state (when
        F_ref is constant and some |alpha| <= pi/2 can hold it).
    reachable_lift : (float, float)
        The lift reachable at some |alpha| <= pi/2 and P in [P_min, P_max], N.
    max_lift_error : float or None
        Largest |F_l - F_ref|, N, while the reference was unreachable.
    P_limits : (float, float)
        The pressure limits, Pa.
    F_ref_range : (float, float)
        Smallest and largest lift reference of the run, N.
    """

    unreachable: list[tuple[float, float]] = field(default_factory=list)
    unreachable_time: float = 0.0
    saturated: list[tuple[float, float]] = field(default_factory=list)
    saturated_time: float = 0.0
    alpha_range: tuple[float, float] | None = None
    rejection_range: tuple[float, float] | None = None
    reachable_lift: tuple[float, float] = (0.0, 0.0)
    max_lift_error: float | None = None
    P_limits: tuple[float, float] = (0.0, 0.0)
    F_ref_range: tuple[float, float] = (0.0, 0.0)

    def message(self) -> str:
        """One-line description (the SaturationWarning's text)."""
        lo, hi = self.F_ref_range
        ref = f"{lo:g} N" if lo == hi else f"in [{lo:g}, {hi:g}] N"
        text = (
            f"lift reference {ref} not reachable at the angle of attack for "
            f"{self.unreachable_time:.3g} s of the run (t = {_fmt_intervals(self.unreachable)})"
        )
        if self.alpha_range is not None:
            a0, a1 = (math.degrees(v) for v in self.alpha_range)
            text += f": alpha reached [{a0:.2f}, {a1:.2f}] deg"
        if self.rejection_range is not None:
            r0, r1 = (math.degrees(v) for v in self.rejection_range)
            text += f", but it can be held only for alpha in [{r0:.2f}, {r1:.2f}] deg"
        elif lo == hi:
            f0, f1 = self.reachable_lift
            text += (
                f", and it is unreachable at any angle of attack (|alpha| <= 90 deg): the "
                f"wing reaches only [{f0:.4g}, {f1:.4g}] N of lift"
            )
        text += (
            f"; the pressure command sat at its limits [{self.P_limits[0]:g}, "
            f"{self.P_limits[1]:g}] Pa for {self.saturated_time:.3g} s"
        )
        if self.max_lift_error is not None:
            text += f" and the lift missed the reference by up to {self.max_lift_error:.4g} N"
        return text + " (details: response.saturation)"


@lru_cache(maxsize=64)
def _reachable_lift(p) -> tuple[float, ...]:
    """Lift at the pressure limits and the angle-of-attack limits, N (a pure function of
    the wing, kept: a study runs many loops of one wing)."""
    from ..blocks.wing import ALPHA_LIMIT
    from ..model.lift import lift_force
    from ..model.statics import equilibrium_theta

    return tuple(
        float(lift_force(equilibrium_theta(P, a, p), a, p))
        for P in (p.P_min, p.P_max)
        for a in (-ALPHA_LIMIT, ALPHA_LIMIT)
    )


@lru_cache(maxsize=64)
def _rejection_range(F_ref: float, p) -> tuple[float, float]:
    """:func:`~wingctl.model.statics.full_rejection_range`, kept (as above)."""
    from ..model.statics import full_rejection_range

    return full_rejection_range(F_ref, p)


@lru_cache(maxsize=64)
def _limit_terms(p) -> tuple:
    """:func:`~wingctl.model.statics.equilibrium_terms` at P_min and P_max, kept (as
    above)."""
    from ..model.statics import equilibrium_terms

    return tuple(equilibrium_terms(P, p) for P in (p.P_min, p.P_max))


def saturation_check(view: BlockView) -> list[Finding]:
    """The lift inversion's run check: was the lift reference reachable? (module notes)."""
    from ..blocks.wing import ALPHA_LIMIT
    from ..model.lift import lift_force
    from ..model.statics import theta_from_terms

    p = view.model.config
    F_ref = view.inputs["F_ref"]
    alpha = view.signal("alpha")
    P_cmd = view.signal("P_cmd")
    if p is None or alpha is None or P_cmd is None:
        return []
    t = view.t
    F_at = [lift_force(theta_from_terms(k, alpha, p), alpha, p) for k in _limit_terms(p)]
    F_lo, F_hi = np.minimum(*F_at), np.maximum(*F_at)
    tol = 1e-9  # N: a reference on the boundary is reachable (rounding of the fit)
    unreach = (F_ref < F_lo - tol) | (F_ref > F_hi + tol)
    sat = (P_cmd <= p.P_min) | (P_cmd >= p.P_max)
    ends = _reachable_lift(p)
    w = _sample_weights(t)
    (unreachable, unreachable_time), (saturated, saturated_time) = (
        _runs(t, w, unreach),
        _runs(t, w, sat),
    )
    rep = SaturationReport(
        unreachable=unreachable,
        unreachable_time=unreachable_time,
        saturated=saturated,
        saturated_time=saturated_time,
        reachable_lift=(min(ends), max(ends)),
        P_limits=(p.P_min, p.P_max),
        F_ref_range=(float(F_ref.min()), float(F_ref.max())),
    )
    if unreach.any():
        rep.alpha_range = (float(alpha[unreach].min()), float(alpha[unreach].max()))
        F_l = view.signal("F_l")
        if F_l is not None:
            rep.max_lift_error = float(np.max(np.abs(F_l - F_ref)[unreach]))
    if np.ptp(F_ref) == 0.0:
        a0, a1 = _rejection_range(float(F_ref[0]), p)
        if a1 >= -ALPHA_LIMIT and a0 <= ALPHA_LIMIT:
            rep.rejection_range = (float(a0), float(a1))
    data = {"saturation": rep}
    if not rep.unreachable:
        return [Finding("info", SaturationWarning, "", data)]
    return [Finding("warning", SaturationWarning, rep.message(), data)]
