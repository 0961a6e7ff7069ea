"""``wingctl analyse``: margins, bandwidths and poles of the linearised loop."""

from __future__ import annotations

import json
import math

from ._main import add_alpha, add_config, add_hydro, add_lift_ref, load_params
from .options import add_numeric
from .sampling import add_sampling, sampling_from

HELP_JSON = (
    "print JSON (SI units, frequencies in rad/s, margins in deg and dB; poles as "
    "[re, im] lists). JSON has no infinity: an infinite gain margin (the phase never "
    "crosses -180 deg) or a missing crossover is null"
)


def register(sub) -> None:
    p = sub.add_parser(
        "analyse",
        help="linear analysis: margins, bandwidths and poles at an operating point",
        description="Linearise the closed loop at (lift reference, alpha) and report the "
        "loop's margins broken at the pressure command and at the curvature measurement, "
        "the bandwidths, the disturbance-rejection limits and the closed-loop, "
        "controller and observer poles.",
    )
    add_lift_ref(p)
    add_alpha(p, default_text="0; not used with --envelope")
    add_config(p)
    add_hydro(p)
    p.add_argument(
        "--envelope",
        action="store_true",
        help="sweep alpha over the full-rejection range of each of the lift references "
        "0.1, 0.15, 0.2, 0.25, 0.3 N (or --lift-ref only) and print the table",
    )
    add_sampling(p)
    add_numeric(
        p,
        "--eskin-drift",
        default=0.0,
        what="e-skin drift rate: how long until the growing bias leaves the e-skin budget "
        "(sensor_budget.drift_time_to_limit_s)",
    )
    p.add_argument("--json", action="store_true", help=HELP_JSON)
    p.set_defaults(func=run)


def _null(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def run(args) -> int:
    from ..analysis import DEFAULT_LIFT_REFS, Analyser, envelope, format_envelope
    from ..analysis.robustness_keys import robustness_summary

    if args.envelope and args.alpha is not None:
        raise ValueError("--alpha is not used with --envelope (it sweeps alpha itself)")
    params = load_params(args.config, args)
    sampling = sampling_from(args, params)
    if args.envelope and sampling is not None:
        raise ValueError("--envelope analyses the continuous loop; not with --sample-rate")
    scale, bias = args.eskin_scale, args.eskin_bias
    sensor = None
    if (scale, bias) != (1.0, 0.0):
        from ..blocks import eskin

        sensor = eskin(params, scale=scale, bias=bias)
    an = Analyser(params, sensor=sensor)
    if args.envelope:
        refs = DEFAULT_LIFT_REFS if args.lift_ref is None else [args.lift_ref]
        env = envelope(lift_refs=refs, analyser=an)
        if args.json:
            rows = [{k: _null(v) for k, v in r.items()} for r in env.rows]
            print(json.dumps(rows, indent=1))
        else:
            print(format_envelope(env))
        return 0
    alpha = 0.0 if args.alpha is None else args.alpha
    res = an.analyse(args.lift_ref, alpha)
    s = res.summary()
    s.update(robustness_summary(res, an.params))
    if args.eskin_drift and s["sensor_budget"] is not None:
        s["sensor_budget"]["drift_rad_s"] = args.eskin_drift
        s["sensor_budget"]["drift_time_to_limit_s"] = _drift_time(
            s["sensor_budget"]["bias_range_rad"], args.eskin_drift
        )
    sampled = None
    if sampling is not None:
        sampled = _sampled(params, sampling, res.op.F_ref, alpha, scale, bias)
        s["sampled"] = sampled
    if args.json:
        print(json.dumps(s, indent=1))
        return 0
    print(_text(res, s, an.params.hydro))
    if sampled is not None:
        print(_sampled_text(sampled))
    return 0


def _drift_time(bias_range, rate: float) -> float | None:
    """Seconds until a bias growing at ``rate`` (rad/s) from 0 leaves ``bias_range``."""
    end = bias_range[1] if rate > 0 else bias_range[0]
    return None if end is None else float(end / rate)


def _sampled(params, sampling, F_ref, alpha, scale, bias) -> dict:
    """The sampled loop's stability and margins per break (JSON-ready)."""
    import numpy as np

    from ..sampled import SampledAnalyser

    an = SampledAnalyser(params, sampling, check_rate=False)
    rho = float(np.max(np.abs(an.closed_loop_poles(F_ref, alpha, scale, bias))))
    m = an.margins(F_ref, alpha, scale, bias)
    return {
        "sample_rate_Hz": sampling.rate_hz,
        "latency_s": sampling.latency_s,
        "eskin_scale": scale,
        "eskin_bias_rad": bias,
        "stable": rho < 1.0,
        "spectral_radius": rho,
        "margins": {at: v.summary() for at, v in m.items()},
    }


def _sampled_text(d: dict) -> str:
    lines = [
        f"sampled loop at {d['sample_rate_Hz']:g} Hz, latency {1e3 * d['latency_s']:g} ms: "
        f"{'stable' if d['stable'] else 'UNSTABLE'} (largest |z| = "
        f"{d['spectral_radius']:.6f})"
    ]
    for at, m in d["margins"].items():
        lo, hi = m["gain_range"]
        lines.append(
            f"  broken at {at}: gain range [{_f(lo, '.4g')}, {_f(hi, '.4g')}], phase margin "
            f"{_f(m['phase_margin_deg'], '.2f', ' deg')}, delay margin "
            f"{_f(None if m['delay_margin_s'] is None else 1e3 * m['delay_margin_s'], '.2f')}"
            f" ms ({m['delay_margin_samples']} samples), disk margin alpha "
            f"{_f(m['disk_margins']['alpha'], '.4f')}"
        )
    return "\n".join(lines)


def _f(v, spec: str, unit: str = "") -> str:
    return "none" if v is None else f"{format(v, spec)}{unit}"


def _text(res, s: dict, hydro: str = "quasi-steady") -> str:
    from ..analysis.break_sweep import ANALYSED_BREAKS

    op = res.op
    mT = res.margins_theta
    lines = (
        []
        if hydro == "quasi-steady"
        else [
            f"wing: {hydro} hydrodynamics (added mass, lift lag); observer and controller on "
            "the paper's quasi-steady model"
        ]
    )
    lines += [
        f"operating point: F_ref = {op.F_ref:g} N, alpha = {op.alpha:g} rad "
        f"({math.degrees(op.alpha):.2f} deg), theta = {op.theta:.4f} rad, P = {op.P:.1f} Pa",
        "loop broken at the pressure command:",
        f"  phase margin {_f(s['phase_margin_deg'], '.1f', ' deg')} at "
        f"{_f(s['crossover_rad_s'], '.3f', ' rad/s')}",
        f"  gain margin  {_f(s['gain_margin_db'], '.1f', ' dB')} at "
        f"{_f(s['gain_margin_freq_rad_s'], '.2f', ' rad/s')}",
        f"  stability margin (min |1 + L|) {_f(s['stability_margin'], '.3f')}",
        "loop broken at the curvature measurement:",
        f"  phase margin {_f(s['theta_meas_phase_margin_deg'], '.1f', ' deg')} at "
        f"{_f(s['theta_meas_crossover_rad_s'], '.3f', ' rad/s')}",
        f"  stable for a gain factor in ({mT.gain_lower:.4g}, {mT.gain_upper:.4g}); "
        f"{mT.rhp_poles} unstable open-loop pole(s)",
        f"  stability margin (min |1 + L|) {_f(s['theta_meas_stability_margin'], '.3f')}",
        "bandwidths (-3 dB):",
        f"  P_cmd -> theta     {_f(s['bandwidth_P_cmd_theta_rad_s'], '.3f', ' rad/s')}",
        f"  theta_ref -> theta {_f(s['bandwidth_theta_ref_theta_rad_s'], '.3f', ' rad/s')}",
        "gust rejection (alpha -> F_l, with / without control):",
        f"  -3 dB rejection bandwidth {_f(s['rejection_bandwidth_rad_s'], '.3f', ' rad/s')}, "
        f"no reduction above {_f(s['rejection_limit_rad_s'], '.3f', ' rad/s')}, "
        f"peak amplification {_f(s['rejection_peak'], '.3f')} at "
        f"{_f(s['rejection_peak_freq_rad_s'], '.2f', ' rad/s')}",
        "poles (rad/s):",
        "  closed loop   " + _poles(res.poles),
        "  alpha known   " + _poles(res.known_alpha_poles),
        "  observer      " + _poles(res.observer_poles),
        "  covariance    " + _poles(res.covariance_poles),
        f"  least damped  zeta = {s['min_damping']:.3f}",
        "robustness at each break (closed loop "
        + ("stable" if s["stable"] else "UNSTABLE")
        + "):",
    ]
    for at, what in ANALYSED_BREAKS.items():
        lo, hi = s["gain_range"][at]
        d = s["disk_margins"][at]
        lines.append(
            f"  {what:<20} gain range [{_f(lo, '.4g')}, {_f(hi, '.4g')}], "
            f"delay margin {_f(s['delay_margin_s'][at], '.4g', ' s')}, "
            f"disk margin {_f(d['alpha'], '.3f')} ({_f(d['phase_deg'], '.1f', ' deg')})"
        )
    sb = s["sensor_budget"]
    if sb is None:
        lines.append(f"  e-skin error budget: not defined here ({s['sensor_budget_note']})")
    else:
        lines += [
            f"  e-skin error budget: scale in [{sb['scale_range'][0]:.4f}, "
            f"{sb['scale_range'][1]:.4f}], bias in [{sb['bias_range_rad'][0] * 1e3:.2f}, "
            f"{sb['bias_range_rad'][1] * 1e3:.2f}] mrad",
            f"  steady lift error {sb['lift_error_per_mrad_N'] * 1e3:.1f} mN per mrad of bias, "
            f"{sb['lift_error_per_percent_scale_N'] * 1e3:.1f} mN per percent of scale",
        ]
        if sb.get("drift_time_to_limit_s") is not None:
            lines.append(
                f"  a drift of {sb['drift_rad_s']:g} rad/s leaves the bias range after "
                f"{sb['drift_time_to_limit_s']:.4g} s"
            )
    return "\n".join(lines)


def _poles(p) -> str:
    out = []
    for z in p:
        if abs(z.imag) < 1e-9 * max(1.0, abs(z)):
            out.append(f"{z.real:.4g}")
        elif z.imag > 0:
            out.append(f"{z.real:.4g}±{z.imag:.4g}j")
    return ", ".join(out)
