"""Robustness margins of a loop broken at one point: gain range, phase, delay and disk.

Conventions: the loop transfer function ``L`` of a break has the closed loop
``1/(1 + L)`` (wingctl's ``L = -G``, :mod:`.linear`).  It may be open-loop
unstable, non-minimal, continuous or discrete (numeric ``dt``).
:func:`break_margins` returns one :class:`BreakMargins`:

- **stable**: from the eigenvalues of the closed loop's state matrix
  (internal stability: cancelled modes count).
- **gain range** ``[k_lo, k_hi]``: the gain factors k around 1 for which
  ``1/(1 + k L)`` stays stable.  Closed-loop poles move continuously with k
  and reach the stability boundary only at a *critical gain*
  ``k = -1/L(jw)`` where L is real and negative: at a phase crossover, at
  DC, or at w -> inf (``L -> D``; for a discrete loop the Nyquist
  frequency).  So stability is constant between consecutive critical gains;
  it is decided by the poles at one gain inside each interval, and the
  stable intervals adjoining k = 1 are merged.  The ends are exact, and
  a lower end is a factor in (0, 1), never a negative "margin".
- **phase margin**: at each gain crossover ``|L(jw_c)| = 1``,
  ``PM = 180 + arg L(jw_c)`` deg in (-180, 180]; the crossover with the
  smallest |PM| is reported (signed, as ``ct.stability_margins`` does).
- **delay margin**: an extra delay tau multiplies L by ``e^{-jw tau}``, so
  the Nyquist curve reaches -1 first at ``tau_i = phi_i / w_i`` with the
  lag ``phi_i = (arg L(jw_i) + pi) mod 2 pi`` in [0, 2 pi) at each gain
  crossover (a negative PM needs a lag of 2 pi + PM); the margin is the
  smallest ``tau_i`` (inf without a crossover, 0 when the loop is already
  unstable or passes through -1).  For a discrete loop ``tau_i`` uses the
  physical frequency and is the continuous-equivalent delay; only whole
  samples ``z^{-m}`` are realisable, so ``delay_margin_samples`` is the
  smallest m that destabilises, found from the poles of ``L z^{-m}``
  (normally ``ceil(tau/dt)``).
- **disk margin**: :func:`~wingctl.analysis.disk.disk_margin` (balanced, skew 0).

Crossovers are found without a frequency grid as the imaginary-axis zeros of
``L(s) - L(-s)`` (phase) and ``1 - L(s) L(-s)`` (gain), merged with the sign
changes of ``Im L`` and ``log |L|`` on :func:`~wingctl.analysis.disk.frequency_grid`,
and polished with Brent's method (:mod:`.boundary`).  A discrete loop is
analysed through its exact continuous equivalent (the Tustin map: same
values on the unit circle, frequencies warped and mapped back).
"""

from __future__ import annotations

import cmath
import itertools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .boundary import (
    STABILITY_RTOL,
    axis_roots,
    axis_zeros,
    closed_loop_poles,
    continuous_equivalent,
    is_stable,
    loop_matrices,
    mirror_product,
    response,
    to_physical,
)
from .disk import disk_margin, frequency_grid

__all__ = ["BreakMargins", "break_margins", "delay_destabilises"]

#: Largest number of delay samples whose closed loop :func:`break_margins` builds to
#: confirm ``delay_margin_samples`` (beyond it the frequency-domain value is reported).
MAX_DELAY_SAMPLES = 2000


def _json(v):
    """JSON has no inf or nan: they become None; tuples become lists."""
    if isinstance(v, tuple | list):
        return [_json(x) for x in v]
    if v is None or isinstance(v, bool | int | str):
        return v
    v = float(v)
    return v if math.isfinite(v) else None


def _db(k: float) -> float:
    if k == 0.0:
        return -math.inf
    return 20.0 * math.log10(k) if math.isfinite(k) else math.inf


@dataclass(frozen=True)
class BreakMargins:
    """Margins of the loop broken at one point (closed loop ``1/(1 + L)``).

    Attributes
    ----------
    at : str
        Break name, e.g. ``"P_cmd"``, ``"theta_meas"``, ``"P_meas"``.
    stable : bool
        The nominal closed loop is (internally) stable, from its poles.
    gain_range : tuple of float
        Stable gain-factor interval ``[k_lo, k_hi]`` containing k = 1
        (dimensionless; ``k_lo`` may be 0, ``k_hi`` inf; nan, nan when unstable).
    phase_margin_deg : float
        Signed phase margin of the gain crossover with the smallest |PM|,
        deg (inf when |L| never crosses 1).
    crossover_rad_s : float
        That gain crossover, rad/s (nan if none).
    delay_margin_s : float
        Smallest extra pure delay that destabilises, s (inf if no crossover,
        0 if unstable); continuous-equivalent for a discrete loop.
    disk_alpha : float
        Balanced disk margin (0 when unstable).
    disk_gain_range : tuple of float
        Its gain-factor interval (dimensionless).
    disk_phase_deg : float
        Its phase margin, deg.
    disk_freq_rad_s : float
        Where the disk margin is smallest, rad/s.
    dt : float or None
        None for a continuous loop, else its sample time, s.
    delay_margin_samples : int or None
        Discrete loop: the smallest number of whole samples of added delay
        that destabilises (0 when unstable, None if continuous or no crossover).
    open_loop_unstable_poles : int
        Poles of L's realisation outside the stability region.
    stable_gain_intervals : tuple of (float, float)
        Every interval of gain factors k > 0 with a stable closed loop.
    critical_gains : tuple of float
        Gain factors at which a closed-loop pole is on the boundary.
    phase_crossovers_rad_s : tuple of float
        Frequencies where L is real and negative (0 = DC), rad/s.
    gain_crossovers_rad_s, phase_margins_deg, delay_margins_s : tuple of float
        Every gain crossover (rad/s) with its phase margin (deg) and delay (s).
    disk_certified : bool
        The disk margin passed the Hamiltonian test (:mod:`.disk`).
    """

    at: str
    stable: bool
    gain_range: tuple[float, float]
    phase_margin_deg: float
    crossover_rad_s: float
    delay_margin_s: float
    disk_alpha: float
    disk_gain_range: tuple[float, float]
    disk_phase_deg: float
    disk_freq_rad_s: float
    dt: float | None
    delay_margin_samples: int | None = None
    open_loop_unstable_poles: int = 0
    stable_gain_intervals: tuple[tuple[float, float], ...] = ()
    critical_gains: tuple[float, ...] = ()
    phase_crossovers_rad_s: tuple[float, ...] = ()
    gain_crossovers_rad_s: tuple[float, ...] = ()
    phase_margins_deg: tuple[float, ...] = ()
    delay_margins_s: tuple[float, ...] = ()
    disk_certified: bool = True

    @property
    def gain_margin_db(self) -> tuple[float, float]:
        """(reduction, increase) of the loop gain tolerated, dB, both >= 0 when stable."""
        lo, hi = self.gain_range
        return -_db(lo), _db(hi)

    def summary(self) -> dict:
        """JSON-ready numbers (inf and nan as None); unit suffixes in the key names."""
        lo_db, hi_db = self.gain_margin_db
        return {
            "at": self.at,
            "stable": self.stable,
            "gain_range": _json(self.gain_range),
            "gain_reduction_margin_db": _json(lo_db),
            "gain_increase_margin_db": _json(hi_db),
            "phase_margin_deg": _json(self.phase_margin_deg),
            "crossover_rad_s": _json(self.crossover_rad_s),
            "delay_margin_s": _json(self.delay_margin_s),
            "delay_margin_samples": self.delay_margin_samples,
            "disk_margins": {
                "alpha": _json(self.disk_alpha),
                "gain_range": _json(self.disk_gain_range),
                "phase_deg": _json(self.disk_phase_deg),
                "freq_rad_s": _json(self.disk_freq_rad_s),
            },
            "open_loop_unstable_poles": self.open_loop_unstable_poles,
            "dt_s": _json(self.dt),
        }


def _stable_intervals(mats, dt, crit: list[float]) -> list[tuple[float, float]]:
    """Maximal intervals of k > 0 with a stable closed loop, from poles between critical gains."""
    edges = [0.0, *sorted(set(crit)), math.inf]
    out: list[tuple[float, float]] = []
    for a, b in itertools.pairwise(edges):
        if a == 0.0:
            k = 1.0 if math.isinf(b) else 0.5 * b
        else:
            k = 2.0 * a if math.isinf(b) else math.sqrt(a * b)
        if is_stable(closed_loop_poles(*mats, k), dt):
            if out and out[-1][1] == a:
                out[-1] = (out[-1][0], b)
            else:
                out.append((a, b))
    return out


def _finite_dc(A, L0: complex) -> bool:
    """L(0) is finite: no pole at s = 0 (within rounding, and the gain there is not huge)."""
    lam = np.abs(np.linalg.eigvals(A)) if A.size else np.zeros(0)
    at_zero = lam.size and lam.min() <= 1e-12 * max(1.0, float(lam.max()))
    return bool(np.isfinite(L0) and not (at_zero and abs(L0) > 1e10))


def delay_destabilises(L, m: int) -> bool:
    """Whether ``1/(1 + z^{-m} L)`` is unstable, from its poles (discrete L, m >= 0 samples).

    Parameters
    ----------
    L : control.StateSpace or control.TransferFunction
        Discrete loop (numeric dt, s).
    m : int
        Whole samples of delay added in the loop.

    Returns
    -------
    bool
    """
    A, B, C, D, dt = loop_matrices(L)
    if dt is None:
        raise ParameterError("delay_destabilises needs a discrete loop (numeric dt > 0 s)")
    if isinstance(m, bool) or not isinstance(m, int | np.integer) or m < 0:
        raise ParameterError(f"delay m = {m!r} samples must be a whole number >= 0")
    return not is_stable(closed_loop_poles(*_delayed(A, B, C, D, m)), dt)


def _delayed(A, B, C, D, m: int):
    """Realisation of ``z^{-m} L``: a shift register of m states before L."""
    if m == 0:
        return A, B, C, D
    n = A.shape[0]
    S = np.eye(m, k=-1)
    Ad = np.block([[A, B @ np.eye(1, m, m - 1)], [np.zeros((m, n)), S]])
    Bd = np.vstack([np.zeros((n, 1)), np.eye(m, 1)])
    Cd = np.hstack([C, D @ np.eye(1, m, m - 1)])
    return Ad, Bd, Cd, np.zeros((1, 1))


def _whole_samples(mats, dt: float, tau: float) -> int:
    """Smallest m >= 1 with ``z^{-m} L`` unstable, starting from ``ceil(tau/dt)``."""
    m0 = max(1, math.ceil(tau / dt - 1e-9))
    if m0 > MAX_DELAY_SAMPLES:
        return m0

    def unstable(m):
        return not is_stable(closed_loop_poles(*_delayed(*mats, m)), dt)

    if unstable(m0) and (m0 == 1 or not unstable(m0 - 1)):
        return m0
    for m in range(1, MAX_DELAY_SAMPLES + 1):  # the Nyquist end moved -1 inside: search
        if unstable(m):
            return m
    return m0


def _im(v: complex) -> float:
    """Im L / |L|, NaN where L is 0 or not finite (the phase-crossover function)."""
    return v.imag / abs(v) if cmath.isfinite(v) and v != 0 else math.nan


def _lg(v: complex) -> float:
    """log |L|, NaN where |L| is 0 or infinite (the gain-crossover function)."""
    a = abs(v)
    return math.log(a) if 0 < a < math.inf else math.nan


def break_margins(L, at: str, *, omega=None) -> BreakMargins:
    """Gain range, phase, delay and disk margins of a loop broken at ``at``.

    Parameters
    ----------
    L : control.StateSpace or control.TransferFunction
        SISO loop transfer function, closed loop ``1/(1 + L)``; continuous or
        discrete with numeric dt (s); may be open-loop unstable or non-minimal.
    at : str
        Name of the break (kept in the result).
    omega : array_like, optional
        Extra frequencies (rad/s, > 0, <= pi/dt if discrete) for the
        crossover and disk-margin searches; the result does not depend on a
        grid (see the module notes).

    Returns
    -------
    BreakMargins

    Raises
    ------
    ParameterError
        For a malformed loop, an empty ``at`` or bad ``omega``.

    Examples
    --------
    >>> import control as ct
    >>> from wingctl.analysis.robust import break_margins
    >>> m = break_margins(ct.tf([2.0], [1.0, -1.0]), "u")  # 2/(s - 1)
    >>> m.stable, m.gain_range, round(m.phase_margin_deg, 6)
    (True, (0.5, inf), 60.0)
    >>> round(m.delay_margin_s, 6), round(m.disk_alpha, 6)   # pi/(3 sqrt 3), 2/3
    (0.6046, 0.666667)
    """
    if not isinstance(at, str) or not at:
        raise ParameterError(f"break name at = {at!r} must be a non-empty string")
    A, B, C, D, dt = loop_matrices(L)
    mats = (A, B, C, D)
    stable = is_stable(closed_loop_poles(*mats), dt)
    ol = np.linalg.eigvals(A) if A.size else np.zeros(0)
    tol = STABILITY_RTOL * max(1.0, float(np.abs(ol).max())) if ol.size else 0.0
    rhp = int(np.sum(ol.real > tol)) if dt is None else int(np.sum(np.abs(ol) > 1.0 + tol))
    Ac, Bc, Cc, Dc = mats if dt is None else continuous_equivalent(A, B, C, D, dt)
    grid = frequency_grid(L, omega)
    wgrid = grid if dt is None else np.tan(grid * dt / 2.0) * (2.0 / dt)

    def Lc(w: float) -> complex:
        return complex(response(Ac, Bc, Cc, Dc, [w])[0])

    # phase crossovers: Im L = 0, from the zeros of L(s) - L(-s) and the grid
    n = Ac.shape[0]
    Ah = np.block([[Ac, np.zeros((n, n))], [np.zeros((n, n)), -Ac]])
    zc = axis_zeros(Ah, np.vstack([Bc, Bc]), np.hstack([Cc, Cc]), np.zeros((1, 1)), rtol=1e-5)

    def im(w):
        return _im(Lc(w))

    Lg = response(Ac, Bc, Cc, Dc, wgrid)  # the grid at once; im and lg of it, point by point
    pcs = axis_roots(im, wgrid, zc, 1e-9, [_im(v) for v in Lg.tolist()])
    crit_w = ([0.0] if _finite_dc(Ac, Lc(0.0)) else []) + pcs
    crit_L = [Lc(w).real for w in crit_w]
    if Dc[0, 0] < 0:
        crit_w.append(math.inf)
        crit_L.append(float(Dc[0, 0]))
    phase_cross = [(w, c) for w, c in zip(crit_w, crit_L, strict=True) if c < 0]
    crit = [-1.0 / c for _, c in phase_cross]
    intervals = _stable_intervals(mats, dt, crit)
    gain_range = next(((a, b) for a, b in intervals if a < 1.0 < b), (math.nan, math.nan))
    # gain crossovers: |L| = 1, from the zeros of 1 - L(s) L(-s) and the grid
    A2, B2, C2, D2 = mirror_product(Ac, Bc, Cc, Dc)
    zg = axis_zeros(A2, B2, -C2, 1.0 - D2, rtol=1e-5)

    def lg(w):
        return _lg(Lc(w))

    gcs = axis_roots(lg, wgrid, zg, 1e-9, [_lg(v) for v in Lg.tolist()])
    w_phys = [float(to_physical(w, dt)) for w in gcs]
    args = [math.atan2(Lc(w).imag, Lc(w).real) for w in gcs]
    pms = [math.degrees(math.remainder(a + math.pi, 2.0 * math.pi)) for a in args]
    pms = [180.0 if p == -180.0 else p for p in pms]
    lags = [(a + math.pi) % (2.0 * math.pi) for a in args]
    delays = [lag / w for lag, w in zip(lags, w_phys, strict=True)]
    if pms:
        j = int(np.argmin(np.abs(pms)))
        pm, wc = pms[j], w_phys[j]
    else:
        pm, wc = math.inf, math.nan
    tau = (min(delays) if delays else math.inf) if stable else 0.0
    samples = None
    if dt is not None and math.isfinite(tau):
        samples = _whole_samples(mats, dt, tau) if stable else 0
    dm = disk_margin(L, omega)
    return BreakMargins(
        at=at,
        stable=stable,
        gain_range=(float(gain_range[0]), float(gain_range[1])),
        phase_margin_deg=float(pm),
        crossover_rad_s=float(wc),
        delay_margin_s=float(tau),
        disk_alpha=dm.alpha,
        disk_gain_range=(float(dm.gain_range[0]), float(dm.gain_range[1])),
        disk_phase_deg=dm.phase_deg,
        disk_freq_rad_s=dm.freq_rad_s,
        dt=dt,
        delay_margin_samples=samples,
        open_loop_unstable_poles=rhp,
        stable_gain_intervals=tuple((float(a), float(b)) for a, b in intervals),
        critical_gains=tuple(sorted(crit)),
        phase_crossovers_rad_s=tuple(float(to_physical(w, dt)) for w, _ in phase_cross),
        gain_crossovers_rad_s=tuple(w_phys),
        phase_margins_deg=tuple(pms),
        delay_margins_s=tuple(delays),
        disk_certified=dm.certified,
    )
