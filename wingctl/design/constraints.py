"""The tuner's hard constraints on one design: margins at every break, envelope point and
e-skin gain (see :mod:`wingctl.design.evaluate` for the list and the reasons)."""

from __future__ import annotations

import math

import control as ct
import numpy as np

from ..analysis import Analyser
from ..analysis.break_sweep import ANALYSED_BREAKS
from ..analysis.point import loop_transfer
from ..analysis.robust import break_margins
from ..errors import OperatingPointError, UnreachableLiftError, WingctlError
from ..model.lift import lift_force
from ..model.statics import full_rejection_range
from ..params import WingParams
from ..params.spec import DesignSpec

__all__ = [
    "END_FRACTION",
    "envelope_alphas",
    "eskin_gain",
    "margin_constraints",
    "sampled_constraints",
]

#: How far inside each end of the full-rejection range the envelope's end points sit,
#: as a fraction of its width (the ends themselves trim at a pressure limit).
END_FRACTION = 0.05


def eskin_gain(lin: ct.StateSpace, g: float) -> ct.StateSpace:
    """A torn loop's linearisation with a gain g on the e-skin reading (its
    ``theta_meas`` output row times g): the small-signal e-skin scale error.  Continuous
    or discrete (the sampled loop's, :meth:`wingctl.sampled.SampledAnalyser.torn`)."""
    i = list(lin.output_labels).index("theta_meas")
    C, D = np.array(lin.C, dtype=float), np.array(lin.D, dtype=float)
    C[i] *= g
    D[i] *= g
    return ct.ss(
        lin.A, lin.B, C, D, lin.dt,
        inputs=lin.input_labels, outputs=lin.output_labels, states=lin.state_labels,
        name=lin.name,
    )  # fmt: skip


def _slack_lower(value: float, bound: float) -> float:
    """value/bound - 1 for a lower bound (inf if the bound is 0)."""
    if bound <= 0.0:
        return math.inf if value >= 0.0 else -1.0
    return float(value / bound - 1.0) if math.isfinite(value) else math.inf


def envelope_alphas(design: WingParams) -> list[float]:
    """The angles of attack analysed: 0 and both ends of the full-rejection range
    (moved inside by :data:`END_FRACTION`), rad."""
    lo, hi = full_rejection_range(design.F_ref, design)
    w = END_FRACTION * (hi - lo)
    return [0.0, lo + w, hi - w]


def margin_constraints(design: WingParams, spec: DesignSpec):
    """The margin constraints of a design (see the module notes).

    Parameters
    ----------
    design : WingParams
        The configuration (its gains, Q, R and T_alpha).
    spec : DesignSpec
        The bounds.

    Returns
    -------
    (dict, dict, float, float)
        Slacks by constraint name, (value, bound) by name, the smallest disk margin
        at the e-skin break, the largest steady lift error (N).
    """
    need_delay = spec.latency_s + 0.5 / spec.sample_rate_hz + spec.delay_margin_min_s
    slacks: dict[str, float] = {}
    details: dict[str, tuple[float, float]] = {}
    eskin_disk, lift_err = math.inf, 0.0

    def put(name, value, bound, slack):
        slacks[name], details[name] = float(slack), (float(value), float(bound))

    scales = sorted({spec.eskin_scale_min, 1.0, spec.eskin_scale_max}, key=lambda g: g != 1)
    an = Analyser(design)
    for a in envelope_alphas(design):
        try:
            res = an.analyse(design.F_ref, a)
        except (UnreachableLiftError, OperatingPointError):
            put(f"steady state a={a:+.3f}", 0.0, 1.0, -1.0)
            continue
        lift_err = max(lift_err, abs(float(lift_force(res.op.theta, a, design)) - design.F_ref))
        for g in scales:
            where = f"a={a:+.3f} g={g:g}"
            lin = eskin_gain(res.torn, g)
            m = {at: break_margins(loop_transfer(lin, at), at) for at in ANALYSED_BREAKS}
            stable = m["theta_meas"].stable
            put(f"stable {where}", float(stable), 1.0, math.inf if stable else -1.0)
            if not stable and a == 0.0 and g == 1.0:
                # the nominal loop is unstable: nothing else is worth computing
                return slacks, details, 0.0, lift_err
            for at, b in m.items():
                d = b.disk_alpha if b.stable else 0.0
                put(f"disk@{at} {where}", d, spec.disk_margin_min,
                    _slack_lower(d, spec.disk_margin_min))  # fmt: skip
                tau = b.delay_margin_s if b.stable else 0.0
                put(f"delay@{at} {where}", tau, need_delay, _slack_lower(tau, need_delay))
                if at == "theta_meas":
                    eskin_disk = min(eskin_disk, d)
            if g == 1.0:
                lo, hi = m["theta_meas"].gain_range
                ok = stable and math.isfinite(lo)
                s_lo = (spec.eskin_scale_min / lo - 1.0 if lo > 0 else math.inf) if ok else -1.0
                s_hi = hi / spec.eskin_scale_max - 1.0 if ok else -1.0
                put(f"gain range low@theta_meas a={a:+.3f}", lo, spec.eskin_scale_min, s_lo)
                put(f"gain range high@theta_meas a={a:+.3f}", hi, spec.eskin_scale_max, s_hi)
    if not math.isfinite(eskin_disk):
        eskin_disk = 0.0
    return slacks, details, eskin_disk, lift_err


def sampled_constraints(design: WingParams, spec: DesignSpec):
    """The margin constraints on the *sampled* loop (``spec.sample_rate_hz``,
    ``spec.latency_s``; :class:`wingctl.sampled.SampledAnalyser`: exact ZOH, the latency
    as whole-sample delays and a split hold interval).

    The same points, gains and bounds as :func:`margin_constraints`, on the discrete
    linearisation; the latency and the hold are in the loop, so the delay margin is
    asked to exceed ``spec.delay_margin_min_s`` only.  Names start with ``sampled``.

    Returns
    -------
    (dict, dict)
        Slacks and (value, bound) by constraint name.
    """
    from ..sampled import Sampling
    from ..sampled.linear import SampledAnalyser, transfer_at

    slacks: dict[str, float] = {}
    details: dict[str, tuple[float, float]] = {}

    def put(name, value, bound, slack):
        slacks[f"sampled {name}"] = float(slack)
        details[f"sampled {name}"] = (float(value), float(bound))

    sampling = Sampling(spec.sample_rate_hz, spec.latency_s)
    an = SampledAnalyser(design, sampling)
    scales = sorted({spec.eskin_scale_min, 1.0, spec.eskin_scale_max}, key=lambda g: g != 1)
    for a in envelope_alphas(design):
        try:
            G = an.torn(design.F_ref, a)
        except WingctlError:
            put(f"steady state a={a:+.3f}", 0.0, 1.0, -1.0)
            continue
        for g in scales:
            where = f"a={a:+.3f} g={g:g}"
            Gg = eskin_gain(G, g)
            m = {at: break_margins(transfer_at(Gg, at), at) for at in ANALYSED_BREAKS}
            stable = m["theta_meas"].stable
            put(f"stable {where}", float(stable), 1.0, math.inf if stable else -1.0)
            for at, b in m.items():
                d = b.disk_alpha if b.stable else 0.0
                put(f"disk@{at} {where}", d, spec.disk_margin_min,
                    _slack_lower(d, spec.disk_margin_min))  # fmt: skip
                tau = b.delay_margin_s if b.stable else 0.0
                put(f"delay@{at} {where}", tau, spec.delay_margin_min_s,
                    _slack_lower(tau, spec.delay_margin_min_s))  # fmt: skip
    return slacks, details
