"""Will it work on the bench? The design on its sampled, delayed, miscalibrated loop.

The design is judged at the bench's sample rate and latency (the report's
``--sample-rate``/``--latency``, else the spec's ``sample_rate_hz`` and
``latency_s``) by :func:`wingctl.studies.bench.bench_study`, beside a second
design: the tuned one shipped with wingctl (``wingctl/data/tuned_100hz.toml``,
found by ``wingctl tune`` with the default spec) when the report is on the
paper's design, else the paper's design.
"""

from __future__ import annotations

import math

from ...params import WingParams
from ...plots.stability_region import plot_stability_region
from ...provenance import config_sha256
from ...sampled import Sampling
from ...sampled.region import stability_region
from ...studies.bench import bench_study, tuned_design
from ...studies.compliance import SpecLine
from ...studies.reproduce import CALIBRATED
from ..format import g
from . import Section

#: How the verdict names each bench requirement of :meth:`BenchDesign.meets`.
REQUIREMENTS = {
    "stable": "stability with the ideal e-skin",
    "eskin_scale_range": "stability over the spec's e-skin scale range",
    "disk_margin": "the disk margin at every break",
    "delay_margin": "the delay margin beyond the latency",
}

BREAK_NAMES = {"P_cmd": "pressure command", "theta_meas": "e-skin", "P_meas": "pressure sensor"}


def _sampling(ctx) -> Sampling:
    if ctx.sampling is not None:
        return ctx.sampling
    return Sampling(ctx.spec.sample_rate_hz, ctx.spec.latency_s)


def study(ctx):
    """This design and its comparison on the bench (shared with spec_lines)."""

    def make():
        paper = WingParams()
        if config_sha256(ctx.params) == config_sha256(paper):
            other, labels = tuned_design(), ("paper's design", "tuned (wingctl tune)")
        else:
            other, labels = paper, ("this design", "paper's design")
        return bench_study(ctx.params, other, _sampling(ctx), labels)

    return ctx.shared("bench", make)


def _f(v, n=3, scale=1.0) -> str:
    v = float(v)
    if math.isnan(v):
        return "-"
    return "inf" if math.isinf(v) else g(v * scale, n)


def _rows(designs, spec) -> list[dict]:
    def row(what, unit, cells):
        return {"what": what, "unit": unit, "cells": cells}

    rows = [
        row("stable with the ideal e-skin", "", ["yes" if d.stable else "NO" for d in designs]),
        row(
            f"stable e-skin scales (spec [{g(spec.eskin_scale_min, 3)}, "
            f"{g(spec.eskin_scale_max, 3)}])",
            "",
            [f"[{_f(d.scale_range[0], 4)}, {_f(d.scale_range[1], 4)}]" for d in designs],
        ),
    ]
    for at, name in BREAK_NAMES.items():
        m = [d.margins[at] for d in designs]
        if at != "theta_meas":  # the e-skin's gain range is the scale row above
            ranges = [f"[{_f(x['gain_lo'])}, {_f(x['gain_hi'])}]" for x in m]
            rows.append(row(f"{name}: gain range", "", ranges))
        rows += [
            row(f"{name}: phase margin", "deg", [_f(x["phase_deg"]) for x in m]),
            row(
                f"{name}: delay margin beyond the latency",
                "ms",
                [_f(x["delay_s"], 3, 1e3) for x in m],
            ),
            row(
                f"{name}: disk margin (spec {g(spec.disk_margin_min, 2)})",
                "",
                [_f(x["disk"]) for x in m],
            ),
        ]
    rows.append(
        row(
            f"steady lift error at these alphas (spec {g(spec.steady_lift_error_max * 1e3, 2)})",
            "mN",
            [_f(d.steady_lift_error_N, 3, 1e3) for d in designs],
        )
    )
    rows.append(
        row(
            f"gust RMSE ratio, sampled ({CALIBRATED} gusts, N16; "
            f"spec {g(spec.gust_rmse_ratio_max, 2)})",
            "",
            [_f(d.rmse_ratio) for d in designs],
        )
    )
    return rows


def _budget(ctx) -> dict:
    from ...analysis.robustness_keys import robustness_summary

    s = robustness_summary(ctx.analysis, ctx.params)
    sb = s["sensor_budget"]
    if sb is None:
        return {"available": False, "note": s["sensor_budget_note"]}
    return {
        "available": True,
        "scale": f"[{g(sb['scale_range'][0], 4)}, {g(sb['scale_range'][1], 4)}]",
        "bias": f"[{g(sb['bias_range_rad'][0] * 1e3, 3)}, {g(sb['bias_range_rad'][1] * 1e3, 3)}]",
        "per_mrad": g(sb["lift_error_per_mrad_N"] * 1e3, 3),
        "per_percent": g(sb["lift_error_per_percent_scale_N"] * 1e3, 3),
    }


def _verdict(designs, spec) -> str:
    out = []
    for d in designs:
        met = d.meets(spec)
        failed = [REQUIREMENTS[k] for k, ok in met.items() if not ok]
        if not failed:
            out.append(f"{d.label}: meets every bench requirement.")
        else:
            out.append(f"{d.label}: fails {'; '.join(failed)}.")
    return " ".join(out)


def collect(ctx):
    designs = study(ctx)
    sp = designs[0].sampling
    region = stability_region(ctx.params, rate_hz=sp.rate_hz)
    data = {
        "rate_hz": g(sp.rate_hz, 4),
        "latency_ms": g(sp.latency_s * 1e3, 3),
        "F_ref": g(ctx.params.F_ref, 3),
        "alphas_deg": ", ".join(g(math.degrees(a), 3) for a in designs[0].alphas),
        "labels": [d.label for d in designs],
        "rows": _rows(designs, ctx.spec),
        "budget": _budget(ctx),
        "verdict": _verdict(designs, ctx.spec),
        "compared": len(designs) > 1,
    }
    return data, {"region": plot_stability_region(region)}


def spec_lines(ctx):
    """The bench's requirements: stable for the e-skin scale range, the disk margin at every
    break, at the bench's sample rate and latency over the envelope's points."""
    d, spec = study(ctx)[0], ctx.spec
    sp = d.sampling
    where = f"sampled at {g(sp.rate_hz, 4)} Hz, latency {g(sp.latency_s * 1e3, 3)} ms"
    lo, hi = d.scale_range
    disk = min(m["disk"] for m in d.margins.values())
    return [
        SpecLine(
            "bench:eskin_scale_min", "lowest stable e-skin scale", where, lo,
            spec.eskin_scale_min, "<=", "", _f(lo, 4), "slope error about the trim",
        ),
        SpecLine(
            "bench:eskin_scale_max", "highest stable e-skin scale", where, hi,
            spec.eskin_scale_max, ">=", "", _f(hi, 4), "slope error about the trim",
        ),
        SpecLine(
            "bench:disk_margin", "disk margin at every break", where, disk,
            spec.disk_margin_min, ">=", "", _f(disk), "worst over breaks and envelope",
        ),
    ]  # fmt: skip


SECTION = Section("bench", 67, collect, spec_lines)
