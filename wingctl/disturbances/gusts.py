"""Angle-of-attack signals: 1-cosine gusts, gust trains, step schedules.

The paper applies "several 1-cosine changes to alpha" (Fig. 10) but gives
neither amplitude nor duration.  :data:`PAPER_GUSTS` is wingctl's documented
family.  Its shape is fixed (four gusts of alternating sign, each followed by
a 1 s pause, after a 2 s lead-in, all of one amplitude and duration). Its two
free numbers were solved so that the closed loop and the constant-pressure
wing give the paper's two lift RMSEs, 0.0734 N and 0.1103 N, at
F_ref = 0.2 N.  That happens at 10.42 deg and 3.556 s: gusts "of order 10
deg", slow enough for the 1 s actuator to follow part of them.  Matching two
numbers with two parameters is a calibration, not a validation;
:func:`wingctl.studies.scenarios.gust_sensitivity` shows how both RMSEs move around
it (docs/paper-notes.md).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "MIXED_GUSTS",
    "PAPER_GUSTS",
    "GustFamily",
    "MixedGusts",
    "gust_train",
    "one_minus_cosine",
    "schedule",
]


def one_minus_cosine(t: ArrayLike, start: float, duration: float, amplitude: float) -> np.ndarray:
    """One 1-cosine gust: ``amplitude/2 (1 - cos(2 pi (t - start)/duration))`` on its window.

    Parameters
    ----------
    t : array_like
        Times, s.
    start, duration : float
        Start time and length of the gust, s (``duration > 0``).
    amplitude : float
        Peak value (rad for an angle of attack), reached at mid-gust.

    Returns
    -------
    ndarray
        Zero outside ``[start, start + duration]``; the signal and its slope
        are continuous.
    """
    if not (duration > 0 and math.isfinite(duration)):
        raise ValueError(f"gust duration = {duration!r} s must be finite and > 0")
    if not (math.isfinite(start) and math.isfinite(amplitude)):
        raise ValueError("gust start and amplitude must be finite")
    t = np.asarray(t, dtype=float)
    phase = (t - start) / duration
    inside = (phase >= 0.0) & (phase <= 1.0)
    out = np.zeros_like(phase)  # the cosine only on the window (a train calls this per gust)
    out[inside] = 0.5 * amplitude * (1.0 - np.cos(2.0 * np.pi * phase[inside]))
    return out


def gust_train(t: ArrayLike, gusts: Sequence[tuple[float, float, float]]) -> np.ndarray:
    """Sum of 1-cosine gusts, each ``(start s, duration s, amplitude rad)``."""
    t = np.asarray(t, dtype=float)
    out = np.zeros_like(t)
    for start, duration, amplitude in gusts:
        out += one_minus_cosine(t, start, duration, amplitude)
    return out


def schedule(t: ArrayLike, steps: Sequence[tuple[float, float]]) -> np.ndarray:
    """Piecewise-constant signal: value ``v_k`` from time ``t_k`` on (``steps`` sorted)."""
    t = np.asarray(t, dtype=float)
    times = np.array([s[0] for s in steps], dtype=float)
    values = np.array([s[1] for s in steps], dtype=float)
    if np.any(np.diff(times) <= 0):
        raise ValueError("schedule times must be strictly increasing")
    idx = np.searchsorted(times, t, side="right") - 1
    return np.where(idx >= 0, values[np.clip(idx, 0, None)], values[0])


@dataclass(frozen=True)
class GustFamily:
    """A train of equal 1-cosine gusts.

    Attributes
    ----------
    amplitude : float
        Peak angle of attack of each gust, rad.
    duration : float
        Length of each gust, s.
    gap : float
        Quiet time after each gust, s.
    lead : float
        Quiet time before the first gust, s.
    signs : tuple of int
        Sign of each gust (+1 or -1), in order.
    """

    amplitude: float
    duration: float
    gap: float = 1.0
    lead: float = 2.0
    signs: tuple[int, ...] = (1, -1, 1, -1)

    def __post_init__(self) -> None:
        for name in ("amplitude", "duration", "gap", "lead"):
            v = getattr(self, name)
            if not math.isfinite(v):
                raise ValueError(f"gust {name} = {v!r} must be finite")
        if self.duration <= 0 or self.gap < 0 or self.lead < 0:
            raise ValueError("gust duration must be > 0 s and gap, lead >= 0 s")
        if not self.signs or any(s not in (-1, 1) for s in self.signs):
            raise ValueError(f"gust signs must be a non-empty tuple of +1/-1, got {self.signs}")

    @property
    def t_end(self) -> float:
        """End of the train (after the last gap), s."""
        return self.lead + len(self.signs) * (self.duration + self.gap)

    def gusts(self) -> list[tuple[float, float, float]]:
        """``(start, duration, amplitude)`` of each gust."""
        return [
            (self.lead + i * (self.duration + self.gap), self.duration, s * self.amplitude)
            for i, s in enumerate(self.signs)
        ]

    def alpha(self, t: ArrayLike) -> np.ndarray:
        """The angle of attack of the train at times t, rad."""
        return gust_train(t, self.gusts())

    def time(self, dt: float) -> np.ndarray:
        """A uniform time grid from 0 to :attr:`t_end`, s."""
        n = round(self.t_end / dt)
        return np.linspace(0.0, n * dt, n + 1)

    def replace(self, **changes) -> GustFamily:
        """A copy with some attributes changed."""
        from dataclasses import replace

        return replace(self, **changes)


#: wingctl's gust family for the paper's gust study (calibrated; see the module docstring).
PAPER_GUSTS = GustFamily(amplitude=math.radians(10.42), duration=3.556)


@dataclass(frozen=True)
class MixedGusts:
    """A train of 1-cosine gusts of mixed amplitude, duration, sign and spacing.

    Drawn once from ``seed`` (numpy's default generator): each gust's amplitude
    and duration uniformly in their ranges, its sign at random, the quiet time
    after it uniformly in ``gap``.  Unlike :data:`PAPER_GUSTS` (four equal gusts,
    calibrated) it mixes short gusts (high reduced frequency, where the lift lag
    and the added mass matter most) with long ones, back to back or apart.  It
    has the interface of :class:`GustFamily` (``time``, ``alpha``, ``gusts``,
    ``t_end``), so every gust study takes it.

    Attributes
    ----------
    seed : int
        Seed of the draw (same seed, same train).
    count : int
        Number of gusts (>= 1).
    amplitude : (float, float)
        Range of the peak angles, rad.
    duration : (float, float)
        Range of the gust lengths, s (> 0).
    gap : (float, float)
        Range of the quiet time after each gust, s (>= 0).
    lead : float
        Quiet time before the first gust, s.
    """

    seed: int = 0
    count: int = 10
    amplitude: tuple[float, float] = (math.radians(2.0), math.radians(12.0))
    duration: tuple[float, float] = (0.5, 6.0)
    gap: tuple[float, float] = (0.0, 1.5)
    lead: float = 2.0

    def __post_init__(self) -> None:
        if isinstance(self.count, bool) or not isinstance(self.count, int) or self.count < 1:
            raise ValueError(f"gust count = {self.count!r} must be an integer >= 1")
        for name, lo_min in (("amplitude", -math.inf), ("duration", 0.0), ("gap", 0.0)):
            lo, hi = getattr(self, name)
            if not (math.isfinite(lo) and math.isfinite(hi) and lo_min <= lo <= hi):
                raise ValueError(f"gust {name} range ({lo}, {hi}) must be finite, lo <= hi")
        if self.duration[0] <= 0 or not (math.isfinite(self.lead) and self.lead >= 0):
            raise ValueError("gust durations must be > 0 s and the lead >= 0 s")

    def gusts(self) -> list[tuple[float, float, float]]:
        """``(start, duration, amplitude)`` of each gust (s, s, rad)."""
        q = np.random.default_rng(self.seed).random((self.count, 4))
        (a0, a1), (d0, d1), (g0, g1) = self.amplitude, self.duration, self.gap
        out, start = [], self.lead
        for qa, qd, qs, qg in q:
            dur = d0 + (d1 - d0) * qd
            out.append((start, dur, (1.0 if qs < 0.5 else -1.0) * (a0 + (a1 - a0) * qa)))
            start += dur + g0 + (g1 - g0) * qg
        return out

    @property
    def t_end(self) -> float:
        """End of the train (after the last gap), s."""
        g = self.gusts()[-1]
        return g[0] + g[1] + self.gap[1]

    def alpha(self, t: ArrayLike) -> np.ndarray:
        """The angle of attack of the train at times t, rad."""
        return gust_train(t, self.gusts())

    def time(self, dt: float) -> np.ndarray:
        """A uniform time grid from 0 to :attr:`t_end`, s."""
        n = round(self.t_end / dt)
        return np.linspace(0.0, n * dt, n + 1)


#: The mixed gust train of the water study (docs/paper-notes.md H11).
MIXED_GUSTS = MixedGusts()
