"""Stability margins, bandwidths, disturbance rejection and pole measures of linear loops.

Conventions (all frequencies in rad/s):

- A loop transfer function ``L`` is taken with the closed loop ``1/(1 + L)``
  (negative feedback).  :func:`loop_margins` wraps ``ct.stability_margins``.
- A loop may be open-loop unstable (the loop broken at the curvature
  measurement is), so :class:`Margins` also gives the *stable gain
  interval*: the range of a gain factor k in the loop, ``1 + k L``, around
  k = 1 over which the closed loop stays stable.  Its ends are the
  critical gains ``1/|L(j w)|`` at the phase crossovers (where the closed
  loop has a pole on the imaginary axis), so the interval is exact when the
  nominal loop is stable.
- bandwidths are in :mod:`.frequency`.
- :func:`rejection` compares the gust path alpha -> F_l with and without
  control through the ratio ``S_d(jw) = T_closed(jw) / T_open(jw)``: the
  fraction of the uncontrolled gust lift that is left with control.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import control as ct
import numpy as np
import scipy.linalg
from scipy.optimize import minimize_scalar

from .frequency import OMEGA, _first_crossing, _Response

__all__ = [
    "Margins",
    "Rejection",
    "damping",
    "loop_margins",
    "minimal_tf",
    "rejection",
]


@dataclass(frozen=True)
class Margins:
    """Classical margins of a loop transfer function L (closed loop 1/(1 + L)).

    Attributes
    ----------
    gain_margin : float
        The gain factor at the phase crossover nearest (in log) to 1, as
        ``ct.stability_margins``; > 1 means the gain may grow by that factor,
        < 1 that it may only shrink.  ``inf`` when the phase never crosses
        -180 deg.
    gain_margin_db : float
        ``20 log10(gain_margin)``, dB.
    gain_margin_freq : float
        Its phase-crossover frequency, rad/s (nan if none).
    phase_margin_deg : float
        Phase margin at the gain crossover nearest to instability, deg
        (inf when |L| never crosses 1).
    crossover : float
        Gain-crossover frequency, rad/s (nan if none).
    stability_margin : float
        Smallest distance of L(jw) to -1 over 0 <= w <= inf (= 1 / peak
        sensitivity).
    stability_margin_freq : float
        Where that distance is smallest, rad/s (0 or inf at an end).
    gain_lower, gain_upper : float
        Stable gain interval (0 and inf when unbounded).
    rhp_poles : int
        Open-loop poles of L in the right half plane (of its state-space
        realisation, so a cancelled unstable pole still counts).
    """

    gain_margin: float
    gain_margin_db: float
    gain_margin_freq: float
    phase_margin_deg: float
    crossover: float
    stability_margin: float
    stability_margin_freq: float
    gain_lower: float
    gain_upper: float
    rhp_poles: int

    @property
    def upper_gain_margin_db(self) -> float:
        """``20 log10(gain_upper)``, dB (inf if unbounded)."""
        return _db(self.gain_upper)

    @property
    def lower_gain_margin_db(self) -> float:
        """``20 log10(gain_lower)``, dB (-inf if unbounded)."""
        return _db(self.gain_lower)

    def as_dict(self) -> dict[str, float]:
        """Plain dict of the fields (floats, int)."""
        return asdict(self)


def _db(g: float) -> float:
    if g == 0:
        return -math.inf
    return 20.0 * math.log10(g) if math.isfinite(g) else math.inf


def minimal_tf(
    sys: ct.StateSpace, rtol: float = 1e-6
) -> tuple[ct.TransferFunction, list[complex]]:
    """The transfer function of a SISO system with its cancelling pole-zero pairs removed.

    Poles are the eigenvalues of A; zeros the finite generalised eigenvalues
    of the system pencil ``[[A, B], [C, D]] - s [[I, 0], [0, 0]]``.  A zero
    within ``rtol * |p|`` of a pole p cancels it (the loop's exact
    cancellations, the PI zero on the actuator pole and the observer's modes
    at the pressure command, agree to about 1e-9).  The gain is matched to
    the state-space response at one frequency.  A polynomial conversion of
    the non-minimal realisation (``ct.tf``) leaves residues of the
    cancellations that can fake crossings (a "gain margin" of 1e25 at
    1e8 rad/s); this one does not.

    Parameters
    ----------
    sys : control.StateSpace
        SISO system.
    rtol : float
        Relative distance under which a pole and a zero cancel.

    Returns
    -------
    (control.TransferFunction, list of complex)
        The minimal transfer function and the cancelled poles.
    """
    T, cancelled, _ = _minimal_tf(sys, rtol)
    return T, cancelled


def _minimal_tf(sys: ct.StateSpace, rtol: float = 1e-6):
    """:func:`minimal_tf`, and the poles of the realisation (eigenvalues of A)."""
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    if n == 0:
        return ct.tf([D[0, 0]], [1.0]), [], np.zeros(0, complex)
    poles = np.linalg.eigvals(A)
    p = list(poles)
    M = np.block([[A, B], [C, D]])
    N = np.zeros_like(M)
    N[:n, :n] = np.eye(n)
    a, b = scipy.linalg.eigvals(M, N, homogeneous_eigvals=True)
    finite = np.abs(b) > 1e-12 * np.abs(a)
    zeros = list(a[finite] / b[finite])
    kept_p, kept_z, cancelled = list(p), [], []
    for z in sorted(zeros, key=abs):
        d = [abs(z - q) for q in kept_p]
        i = int(np.argmin(d)) if d else -1
        if i >= 0 and d[i] <= rtol * abs(kept_p[i]):
            cancelled.append(complex(kept_p.pop(i)))
        else:
            kept_z.append(z)
    s0 = 1j * (1.0 + float(np.median(np.abs(p))))
    G0 = complex(_Response(sys)([s0.imag])[0])
    k = G0 * np.prod([s0 - q for q in p]) / np.prod([s0 - z for z in zeros])
    num = (k * np.poly(kept_z)).real if kept_z else np.array([k.real])
    return ct.tf(num, np.poly(kept_p).real), cancelled, poles


def loop_margins(L: ct.StateSpace | ct.TransferFunction) -> Margins:
    """Gain, phase and stability margins of a SISO loop transfer function.

    Parameters
    ----------
    L : control.StateSpace or control.TransferFunction
        Loop transfer function, closed loop ``1/(1 + L)``.

    Returns
    -------
    Margins

    Examples
    --------
    >>> import control as ct
    >>> from wingctl.analysis import loop_margins
    >>> m = loop_margins(ct.tf([4.0], [1.0, 4.0, 0.0]))     # 4/(s(s+4))
    >>> round(m.phase_margin_deg, 1), m.gain_margin
    (76.3, inf)
    """
    if not L.issiso():
        raise ValueError(f"a loop transfer function must be SISO, got {L.ninputs}x{L.noutputs}")
    if isinstance(L, ct.TransferFunction):
        T, poles = L, L.poles()
    else:
        T, _, poles = _minimal_tf(L)
    gm, pm, sm, wpc, wgc, wms = (np.atleast_1d(v) for v in ct.stability_margins(T, True))
    if gm.size and np.isfinite(gm).any():
        with np.errstate(divide="ignore"):
            i = int(np.argmin(np.abs(np.log(gm))))
        g, gw = float(gm[i]), float(wpc[i])
    else:
        g, gw = math.inf, math.nan
    if pm.size:
        j = int(np.argmin(np.abs(pm)))
        p, pw = float(pm[j]), float(wgc[j])
    else:
        p, pw = math.inf, math.nan
    # ct.stability_margins returns the interior minima of |1 + L(jw)| only; the
    # distance may be smallest at w = 0 (the loop at the e-skin) or w -> inf
    cands = [(float(v), float(f)) for v, f in zip(sm, wms, strict=True)]
    L0 = complex(T(0.0)) if np.all(np.abs(poles) > 0) else complex(math.inf)
    if math.isfinite(abs(L0)):
        cands.append((abs(1.0 + L0), 0.0))
    num, den = T.num[0][0], T.den[0][0]
    L_inf = num[0] / den[0] if len(np.trim_zeros(num, "f")) == len(den) else 0.0
    cands.append((abs(1.0 + L_inf), math.inf))
    s, sw = min(cands)
    lower = float(gm[gm < 1].max()) if np.any(gm < 1) else 0.0
    upper = float(gm[gm > 1].min()) if np.any(gm > 1) else math.inf
    rhp = int(np.sum(np.real(poles) > 0))
    return Margins(
        gain_margin=g,
        gain_margin_db=_db(g),
        gain_margin_freq=gw,
        phase_margin_deg=p,
        crossover=pw,
        stability_margin=s,
        stability_margin_freq=sw,
        gain_lower=lower,
        gain_upper=upper,
        rhp_poles=rhp,
    )


@dataclass(frozen=True)
class Rejection:
    """How much of a gust's lift the control removes, by frequency.

    With ``S_d(jw) = T_closed(jw) / T_open(jw)`` (gust path alpha -> F_l with
    control over without, at the same operating point):

    Attributes
    ----------
    bandwidth : float
        Disturbance-rejection bandwidth, rad/s: the first frequency at which
        |S_d| rises to 1/sqrt(2) (-3 dB).  Below it control removes at
        least 29 % of the gust lift.
    limit : float
        The first frequency at which |S_d| reaches 1, rad/s: gusts faster
        than this are not reduced by the control (inf if never).
    peak : float
        max |S_d| (> 1 means some gust frequencies are amplified).
    peak_freq : float
        Where, rad/s.
    dc : float
        |S_d(0)|: the steady-state fraction left (0 with integral action
        and a correct observer).
    """

    bandwidth: float
    limit: float
    peak: float
    peak_freq: float
    dc: float


def rejection(closed: ct.StateSpace, open_: ct.StateSpace) -> Rejection:
    """The disturbance-rejection measures of :class:`Rejection`.

    Parameters
    ----------
    closed, open_ : control.StateSpace
        SISO alpha -> F_l with and without control.

    Returns
    -------
    Rejection
    """

    Gc, Go = _Response(closed), _Response(open_)

    def ratio(w):
        return np.abs(Gc(w) / Go(w))

    r = ratio(OMEGA)
    k = int(np.argmax(r))
    lo, hi = math.log(OMEGA[max(k - 1, 0)]), math.log(OMEGA[min(k + 1, OMEGA.size - 1)])
    best = minimize_scalar(
        lambda lw: -float(ratio(np.array([math.exp(lw)]))[0]),
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-8},
    )
    return Rejection(
        bandwidth=_first_crossing(ratio, 1 / math.sqrt(2), OMEGA, True),
        limit=_first_crossing(ratio, 1.0, OMEGA, True),
        peak=max(float(r[k]), -float(best.fun)),
        peak_freq=math.exp(best.x) if -best.fun > r[k] else float(OMEGA[k]),
        dc=float(ratio(np.array([0.0]))[0]),
    )


def damping(poles: np.ndarray) -> np.ndarray:
    """Damping ratio ``-Re(p)/|p|`` of each pole (1 for a stable real pole)."""
    p = np.asarray(poles, dtype=complex)
    mag = np.abs(p)
    with np.errstate(invalid="ignore", divide="ignore"):
        z = np.where(mag > 0, -p.real / mag, 1.0)
    return z
