"""What a tune found, as text, JSON, a CSV table of every design and a config TOML."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from ..analysis.break_sweep import ANALYSED_BREAKS
from ..params import WingParams
from .evaluate import Evaluation
from .search import TuneResult

__all__ = ["front_lines", "front_table", "result_json", "text_lines", "tuned_toml", "worst"]


def worst(e: Evaluation, kind: str, at: str) -> tuple[float, float]:
    """(smallest value, its bound) of one kind of constraint (``disk``, ``delay``) at
    one break over every envelope point and e-skin scale (nan if none)."""
    rows = [v for k, v in e.details.items() if k.startswith(f"{kind}@{at} ")]
    if not rows:
        return math.nan, math.nan
    return min(rows, key=lambda r: r[0])


def per_scale(e: Evaluation, kind: str, at: str) -> dict[float, float]:
    """The smallest value of a constraint kind at one break over the envelope, per e-skin
    gain g (the ``g=`` of the constraint names)."""
    out: dict[float, float] = {}
    for k, (v, _) in e.details.items():
        if k.startswith(f"{kind}@{at} ") and " g=" in k:
            g = float(k.rsplit("g=", 1)[1])
            out[g] = min(out.get(g, math.inf), v)
    return dict(sorted(out.items()))


def gain_range(e: Evaluation) -> tuple[float, float]:
    """The e-skin's small-signal stable gain range at alpha = 0 (nan if unknown)."""
    lo = next((v[0] for k, v in e.details.items() if k.startswith("gain range low@")
               and "a=+0.000" in k), math.nan)  # fmt: skip
    hi = next((v[0] for k, v in e.details.items() if k.startswith("gain range high@")
               and "a=+0.000" in k), math.nan)  # fmt: skip
    return lo, hi


def _j(v):
    if isinstance(v, dict):
        return {k: _j(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_j(x) for x in v]
    if isinstance(v, bool | str) or v is None:
        return v
    v = float(v)
    return v if math.isfinite(v) else None


def evaluation_json(e: Evaluation) -> dict:
    """JSON-ready numbers of one design (inf and nan as null)."""
    out = {
        "values": e.values,
        "rmse_ratio": e.rmse_ratio,
        "feasible": e.feasible,
        "binding": e.binding,
        "binding_text": e.describe_binding(),
        "smallest_slack": e.margin,
        "eskin_disk_margin": e.eskin_disk,
        "eskin_gain_range": list(gain_range(e)),
        "steady_lift_error_N": e.steady_lift_error_N,
        "disk_margin": {at: worst(e, "disk", at)[0] for at in ANALYSED_BREAKS},
        "delay_margin_s": {at: worst(e, "delay", at)[0] for at in ANALYSED_BREAKS},
        "sampled_disk_margin": {at: worst(e, "sampled disk", at)[0] for at in ANALYSED_BREAKS},
        "sampled_delay_margin_s": {at: worst(e, "sampled delay", at)[0] for at in ANALYSED_BREAKS},
    }
    return _j(out)


def result_json(r: TuneResult) -> dict:
    """The ``wingctl tune --json`` document."""
    spec = r.setting.spec
    return _j(
        {
            "feasible": r.chosen is not None,
            "chosen": None if r.chosen is None else evaluation_json(r.chosen),
            "closest": evaluation_json(r.closest),
            "paper": evaluation_json(r.paper_sampled or r.paper),
            "sampled_checked": len(r.checked),
            "evaluations": len(r.evaluations),
            "feasible_count": int(r.feasible.sum()),
            "front_count": int(r.front.sum()),
            "seconds": r.seconds,
            "delay_required_s": spec.latency_s
            + 0.5 / spec.sample_rate_hz
            + spec.delay_margin_min_s,
            "disk_margin_min": spec.disk_margin_min,
            "eskin_scale_range": [spec.eskin_scale_min, spec.eskin_scale_max],
        }
    )


def text_lines(r: TuneResult, static: dict | None = None) -> list[str]:
    """The human-readable summary: the chosen design beside the paper's."""
    spec = r.setting.spec
    need = spec.latency_s + 0.5 / spec.sample_rate_hz + spec.delay_margin_min_s
    if r.chosen is not None:
        shown, label = r.chosen, "tuned"
    elif r.checked:
        shown, label = r.checked[0], "best"  # continuous-feasible, fails sampled
    else:
        shown, label = r.closest, "closest"
    base = "paper" if r.setting.params == WingParams() else "base"
    out = [
        f"{len(r.evaluations)} designs in {r.seconds:.0f} s, {int(r.feasible.sum())} feasible "
        f"(spec: disk margin >= {spec.disk_margin_min:g}, delay margin >= {1e3 * need:.1f} ms "
        f"= latency {1e3 * spec.latency_s:g} + ZOH {1e3 * 0.5 / spec.sample_rate_hz:g} + "
        f"{1e3 * spec.delay_margin_min_s:g} ms, e-skin scale in [{spec.eskin_scale_min:g}, "
        f"{spec.eskin_scale_max:g}])",
        f"{'':<34}{base:>12}{label:>12}",
    ]
    pv, tv = r.paper.values, shown.values
    for k in tv:
        out.append(f"{k:<34}{pv.get(k, math.nan):>12.4g}{tv[k]:>12.4g}")
    out.append(f"{'RMSE ratio (gusts)':<34}{r.paper.rmse_ratio:>12.4f}{shown.rmse_ratio:>12.4f}")
    for at in ANALYSED_BREAKS:
        out.append(
            f"{'disk margin, min @' + at:<34}{worst(r.paper, 'disk', at)[0]:>12.3f}"
            f"{worst(shown, 'disk', at)[0]:>12.3f}"
        )
    for at in ANALYSED_BREAKS:
        out.append(
            f"{'delay margin ms, min @' + at:<34}{1e3 * worst(r.paper, 'delay', at)[0]:>12.1f}"
            f"{1e3 * worst(shown, 'delay', at)[0]:>12.1f}"
        )
    (plo, phi), (tlo, thi) = gain_range(r.paper), gain_range(shown)
    out.append(f"{'e-skin gain range at alpha = 0':<34}{f'[{plo:.3g}, {phi:.3g}]':>14}"
               f"{f'[{tlo:.3g}, {thi:.3g}]':>14}")  # fmt: skip
    out.append(
        f"{'steady lift error, max (mN)':<34}{1e3 * r.paper.steady_lift_error_N:>12.2f}"
        f"{1e3 * shown.steady_lift_error_N:>12.2f}"
    )
    loops = [("", "continuous loop (delay margin asked: latency + hold + margin)")]
    if any(k.startswith("sampled ") for k in shown.slacks):
        loops.append(("sampled ", f"sampled loop at {spec.sample_rate_hz:g} Hz, "
                      f"{1e3 * spec.latency_s:g} ms (delay margin beyond them)"))  # fmt: skip
    for prefix, what in loops:
        out.append(f"{label} design, {what}; per e-skin gain, min over the envelope, "
                   "disk / delay ms:")  # fmt: skip
        for g in per_scale(shown, prefix + "disk", "theta_meas"):
            cells = [
                f"{at} {per_scale(shown, prefix + 'disk', at).get(g, math.nan):.3f} / "
                f"{1e3 * per_scale(shown, prefix + 'delay', at).get(g, math.nan):.0f}"
                for at in ANALYSED_BREAKS
            ]
            out.append(f"  g = {g:g}: " + ", ".join(cells))
    if static:
        out.append(
            "true e-skin scale error, steady state at alpha = 0: "
            + ", ".join(f"g = {g:g}: {v}" for g, v in static.items())
        )
    if r.chosen is None and r.checked:
        out.append(
            f"NO design meets the spec on the sampled loop ({len(r.checked)} continuous-"
            f"feasible designs checked). The best one's binding constraint: "
            + r.checked[0].describe_binding()
        )
    elif r.chosen is None:
        out.append(
            "NO design meets the spec. Binding constraint of the closest design: "
            + r.closest.describe_binding()
        )
    else:
        out.append(f"binding constraint of the tuned design: {r.chosen.describe_binding()}")
    out.append(f"the {base} design: {(r.paper_sampled or r.paper).describe_binding()}")
    out += front_lines(r)
    return out


def front_lines(r: TuneResult, limit: int = 20) -> list[str]:
    """The Pareto front as a text table, by increasing e-skin disk margin."""
    idx = [int(i) for i in np.flatnonzero(r.front)]
    idx.sort(key=lambda i: r.evaluations[i].eskin_disk)
    if not idx:
        return ["Pareto front: empty (no design has a finite RMSE ratio)"]
    names = list(r.evaluations[idx[0]].values)
    out = [
        f"Pareto front ({len(idx)} designs; all but the disk margins met"
        + ("" if any(r.evaluations[i].relaxed_feasible for i in idx) else ": none, all shown")
        + "):",
        f"{'disk':>7}{'ratio':>8}{'ok':>4}" + "".join(f"{n:>12}" for n in names),
    ]
    step = max(1, -(-len(idx) // limit))
    for i in idx[::step]:
        e = r.evaluations[i]
        out.append(
            f"{e.eskin_disk:7.3f}{e.rmse_ratio:8.4f}{'yes' if e.feasible else 'no':>4}"
            + "".join(f"{e.values[n]:12.4g}" for n in names)
        )
    return out


def front_table(r: TuneResult) -> tuple[list[str], list[list]]:
    """(header, rows) of every evaluated design, with its stage and front membership."""
    names = list(r.evaluations[0].values) if r.evaluations else []
    header = ["design", "feasible", "front", "rmse_ratio", "eskin_disk_margin",
              "smallest_slack", "steady_lift_error_N", *names, "binding"]  # fmt: skip
    rows = []
    for i, (e, f) in enumerate(zip(r.evaluations, r.front, strict=True)):
        rows.append(
            [i, int(e.feasible), int(bool(f)), e.rmse_ratio, e.eskin_disk, e.margin,
             e.steady_lift_error_N, *[e.values[n] for n in names], e.binding]
        )  # fmt: skip
    return header, rows


def write_front_csv(r: TuneResult, path: str | Path) -> None:
    """Write :func:`front_table` as CSV (atomically)."""
    import csv

    from ..files import atomic_write

    header, rows = front_table(r)
    with atomic_write(path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for row in rows:
            w.writerow([f"{v:.6g}" if isinstance(v, float) else v for v in row])


def tuned_toml(r: TuneResult) -> str:
    """The tuned configuration with its ``[spec]`` and a comment on how it was found."""
    from ..provenance import comment_block

    e = r.chosen
    if e is None:
        raise ValueError("no feasible design to write")
    space, base = r.setting.space, r.setting.params
    params = space.apply(base, e.values)
    name = base.name if base.name.endswith("(tuned)") else f"{base.name} (tuned)"
    params = params.replace(name=name)
    record = {
        "title": "wingctl tune",
        "rmse_ratio": float(e.rmse_ratio),
        "paper_rmse_ratio": float(r.paper.rmse_ratio),
        "eskin_disk_margin": float(e.eskin_disk),
        "smallest_slack": float(e.margin),
        "binding": e.binding,
        "steady_lift_error_N": float(e.steady_lift_error_N),
        "evaluations": len(r.evaluations),
        "sampled_rate_hz": float(r.setting.spec.sample_rate_hz),
        "sampled_latency_s": float(r.setting.spec.latency_s),
        "gusts": ", ".join(r.setting.alpha_files) or "the paper's",
    }
    text = comment_block(record) + params.to_toml() + "\n" + r.setting.spec.to_toml()
    return re.sub(r"\n{3,}", "\n\n", text)


def feasible_points(r: TuneResult) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rmse ratio, e-skin disk margin, feasible) arrays of every design (for plots)."""
    ratio = np.array([e.rmse_ratio for e in r.evaluations], dtype=float)
    disk = np.array([e.eskin_disk for e in r.evaluations], dtype=float)
    return ratio, disk, r.feasible
