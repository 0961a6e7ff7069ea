"""How the e-skin loop is sampled: the rate, the latency and the slowest rate that can work.

:class:`Sampling` is the digital implementation's timing: the controller reads
the e-skin and the pressure sensor at the instants ``t_k = t_0 + k T``
(``T = 1 / rate_hz``), computes a command at once, and the command reaches the
actuator ``latency_s`` after its sample, held (zero-order hold) until the next
one arrives.  The latency may be any value >= 0, also a non-multiple of T:
``L = m T + phi T`` with ``m`` whole samples and a fraction ``phi`` in [0, 1)
(:attr:`Sampling.whole_samples`, :attr:`Sampling.fraction`).

The minimum rate (:func:`min_sample_rate`).  A sampled controller acts only
below the Nyquist frequency ``pi f_s`` (rad/s), and its hold alone lags by
``w T / 2``, which reaches 90 deg at ``w = pi f_s``.  A loop whose gain
crosses 1 at ``w_c`` therefore cannot possibly keep its phase margin once
``pi f_s <= w_c``: ``f_min = max_c w_c / pi`` over the gain crossovers of the
continuous loop broken at the pressure command, the e-skin and the pressure
sensor, at the design point (``params.F_ref``, alpha = 0).  For the paper's
design the fastest crossover is 22.2 rad/s at the pressure sensor, so
``f_min`` = 7.06 Hz (docs/paper-notes.md S3).  It is a necessary bound, not a
sufficient one: stability at a rate above it is what the sampled analysis
(:mod:`wingctl.sampled.linear`) decides.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

from ..errors import ParameterError
from ..params import WingParams

__all__ = ["Sampling", "check_sampling", "min_sample_rate"]

#: Largest rate accepted, Hz: beyond it a period is below 10 us and the per-period
#: substep counts of the plant and the observer are no longer meaningful.
MAX_RATE_HZ = 1e5
#: Largest latency accepted, s: an hour; only finiteness matters physically.
MAX_LATENCY_S = 3600.0


def _real(name: str, v, unit: str) -> float:
    if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
        raise ParameterError(f"{name} = {v!r} {unit} must be a finite number")
    return float(v)


@dataclass(frozen=True)
class Sampling:
    """The timing of the digital e-skin loop.

    Parameters
    ----------
    rate_hz : float
        Sample rate f_s of the e-skin and the pressure sensor (and the controller
        step), Hz, in (0, 1e5].
    latency_s : float
        Delay from a sample to its command reaching the actuator, s, in
        [0, 3600]; any value, also a non-multiple of the period.

    Raises
    ------
    ParameterError
        A rate not in (0, 1e5] Hz or a latency not in [0, 3600] s (or not finite).
        Whether the rate is fast enough for a wing is :func:`check_sampling`'s.

    Examples
    --------
    >>> s = Sampling(100.0, 0.025)
    >>> s.period_s, s.whole_samples, round(s.fraction, 12)
    (0.01, 2, 0.5)
    """

    rate_hz: float
    latency_s: float = 0.0

    def __post_init__(self) -> None:
        f = _real("sample rate", self.rate_hz, "Hz")
        if not 0.0 < f <= MAX_RATE_HZ:
            raise ParameterError(
                f"sample rate = {f!r} Hz is outside its valid range (0, {MAX_RATE_HZ:g}] Hz"
            )
        lat = _real("latency", self.latency_s, "s")
        if not 0.0 <= lat <= MAX_LATENCY_S:
            raise ParameterError(
                f"latency = {lat!r} s is outside its valid range [0, {MAX_LATENCY_S:g}] s"
            )
        object.__setattr__(self, "rate_hz", f)
        object.__setattr__(self, "latency_s", lat)

    @property
    def period_s(self) -> float:
        """The sample period T = 1 / f_s, s."""
        return 1.0 / self.rate_hz

    @property
    def whole_samples(self) -> int:
        """m: the whole periods in the latency (``L = (m + phi) T``)."""
        m = math.floor(self.latency_s * self.rate_hz + 1e-9)
        return int(m)

    @property
    def fraction(self) -> float:
        """phi in [0, 1): the fractional period of the latency (0 when L = m T to 1e-9 T)."""
        phi = self.latency_s * self.rate_hz - self.whole_samples
        return 0.0 if phi < 1e-9 else float(phi)

    @property
    def queue_length(self) -> int:
        """Commands the hold remembers: m, plus one when the latency has a fraction."""
        return self.whole_samples + (1 if self.fraction > 0.0 else 0)

    def describe(self) -> str:
        """One line, e.g. ``100 Hz, latency 20 ms``."""
        return f"{self.rate_hz:g} Hz, latency {1e3 * self.latency_s:g} ms"


def min_sample_rate(params: WingParams | None = None) -> float:
    """The slowest sample rate the wing's loop could possibly work at, Hz.

    ``max_c w_c / pi``: the Nyquist frequency must exceed every gain crossover
    ``w_c`` of the continuous loop broken at the pressure command, the e-skin
    and the pressure sensor (design point ``params.F_ref``, alpha = 0; the module
    notes say why).

    Parameters
    ----------
    params : WingParams, optional
        The wing and its design (gains, observer tuning); default the paper's.

    Returns
    -------
    float
        Hz (7.06 for the paper's design).
    """
    from ..analysis import Analyser
    from ..analysis.break_sweep import margins_at

    res = Analyser(params).analyse()
    w = [w for m in margins_at(res).values() for w in m.gain_crossovers_rad_s]
    return max(w, default=0.0) / math.pi


def check_sampling(sampling: Sampling, params: WingParams | None = None) -> Sampling:
    """``sampling`` if its rate is at least :func:`min_sample_rate` of the wing.

    Raises
    ------
    ParameterError
        Naming the rate and the valid range ``[f_min, 1e5]`` Hz.
    TypeError
        ``sampling`` is not a :class:`Sampling`.
    """
    if not isinstance(sampling, Sampling):
        raise TypeError(f"sampling must be a Sampling, got {type(sampling).__name__}")
    f_min = min_sample_rate(params)
    if sampling.rate_hz < f_min:
        raise ParameterError(
            f"sample rate = {sampling.rate_hz:g} Hz is outside its valid range "
            f"[{f_min:.4g}, {MAX_RATE_HZ:g}] Hz for this design (the Nyquist frequency must "
            "exceed the loop's fastest gain crossover)"
        )
    return sampling
