"""``wingctl montecarlo``: many gust runs over gusts and plant uncertainty."""

from __future__ import annotations

import argparse
import json
import math

from ._main import add_config, add_hydro, load_params
from .options import add_numeric
from .outputs import add_force, add_output
from .sampling import add_sampling, describe, sampling_from


def register(sub) -> None:
    p = sub.add_parser(
        "montecarlo", help="closed-loop gust runs over gust and plant-parameter uncertainty"
    )
    add_numeric(p, "--n", default=100)
    add_numeric(p, "--seed", default=0, what="seed of the samples (same seed, same runs)")
    add_numeric(p, "--workers", default_text="the CPU count")
    add_numeric(p, "--dt", default=0.02)
    add_config(p, "nominal wing configuration, TOML")
    add_hydro(p)
    add_sampling(p)
    p.add_argument(
        "--from-calibration",
        action="append",
        metavar="RESULT.json",
        help="sample the plant from a calibration's estimates and covariance (a wingctl "
        "calibrate --json result; repeat for several stages) instead of the default spread; "
        "non-physical draws are refused and drawn again. The nominal wing is --config, else "
        "the last result's calibrated configuration",
    )
    p.add_argument("--json", action="store_true", help="print JSON {n, seed, summary, runs}")
    add_output(
        p,
        "-o",
        "--output",
        dest="output",
        metavar="OUT.csv",
        help=HELP_OUTPUT,
    )
    add_force(p)
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on a Dask cluster: the scheduler's address, e.g. tcp://HOST:PORT (start one "
        "with 'dask scheduler' and its workers with 'dask worker ADDRESS'); default: local "
        "worker processes. The results equal the local ones",
    )
    p.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="progress bar on stderr (default: when stderr is a terminal)",
    )
    p.set_defaults(func=run)


def _summary(df) -> dict:
    from ..studies.montecarlo import METRICS

    ok = df[df["error"] == ""]
    out = {
        "runs": len(df),
        "failed": int((df["error"] != "").sum()),
        "unstable": int((~df["stable"].astype(bool)).sum()),
    }
    for m in METRICS:
        if m == "stable":
            continue
        col = ok[m].astype(float)
        out[m] = (
            {
                "mean": float(col.mean()),
                "std": float(col.std()),
                "p05": float(col.quantile(0.05)),
                "p50": float(col.median()),
                "p95": float(col.quantile(0.95)),
                "max": float(col.max()),
            }
            if len(col)
            else None
        )
    return out


def _clean(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if hasattr(v, "item"):
        return _clean(v.item())
    return v


def _calibrated(args, p):
    """The Uncertainty of --from-calibration and the nominal wing it is centred on."""
    from pathlib import Path

    from ..calibrate.distribution import read_distributions
    from ..errors import ParameterError
    from ..params import WingParams
    from ..params.toml import params_from_dict
    from ..studies.montecarlo import Uncertainty

    files = args.from_calibration
    if args.output and any(Path(args.output).resolve() == Path(f).resolve() for f in files):
        raise ParameterError(f"-o {args.output}: refusing to overwrite the input file")
    dist = read_distributions(files)
    if args.config is None:
        data = json.loads(Path(files[-1]).read_text(encoding="utf-8"))
        config = {k: tuple(v) if isinstance(v, list) else v for k, v in data["config"].items()}
        p = params_from_dict(WingParams, config, files[-1])
    for k, m in zip(dist.names, dist.mean, strict=True):
        if hasattr(p, k) and not math.isclose(float(getattr(p, k)), float(m), rel_tol=1e-9):
            raise ParameterError(
                f"--from-calibration: the calibrated {k} = {m:.6g} is not the nominal wing's "
                f"{float(getattr(p, k)):.6g}; give the calibrated configuration (-o of the "
                "same calibration) with --config"
            )
    return Uncertainty.from_calibration(dist), p


def _client(address: str):
    """A Dask client for the scheduler at ``address`` (one line on failure, exit 2)."""
    if "://" not in address or not address.split("://", 1)[1]:
        raise ValueError(
            f"--scheduler {address!r} is not a Dask scheduler address (scheme://host:port, "
            "e.g. tcp://127.0.0.1:8786)"
        )
    from distributed import Client

    try:
        return Client(address, timeout=10)
    except OSError as exc:
        raise ValueError(
            f"cannot connect to the Dask scheduler at {address}: {' '.join(str(exc).split())}"
        ) from None


HELP_OUTPUT = (
    "write every run as CSV, opened by a comment block (TOML after '# '): wingctl's version, "
    "the configuration's SHA-256, the seed, the settings and each column's unit "
    "(wingctl.io.read_provenance reads it; pandas: comment='#')"
)

#: Units of the Monte Carlo columns that are not WingParams fields.
COLUMN_UNITS = {
    "run": "",
    "amplitude": "rad",
    "duration": "s",
    "eskin_scale": "",
    "eskin_bias": "rad",
    "stable": "bool",
    "lift_rmse": "N",
    "lift_peak_error": "N",
    "alpha_hat_rmse": "rad",
    "alpha_hat_peak_error": "rad",
    "saturation_time": "s",
    "error": "text (empty when the run succeeded)",
}


def _provenance(args, p, df, spec) -> dict:
    """The comment block of ``-o``: version, configuration, seed, settings, column units."""
    import dataclasses

    from ..provenance import config_sha256, wingctl_version

    fields = {f.name: f.metadata.get("unit", "") for f in dataclasses.fields(p)}
    units = {c: COLUMN_UNITS.get(c, fields.get(c, "")) for c in ["run", *df.columns]}
    rec = {
        "title": "wingctl montecarlo output: one row per run, SI units, angles in rad",
        "wingctl_version": wingctl_version(),
        "command": "montecarlo",
        "config": p.name,
        "config_file": "" if args.config is None else str(args.config),
        "config_sha256": config_sha256(p),
        "hydro": p.hydro,
        "n": int(args.n),
        "seed": int(args.seed),
        "dt_s": float(args.dt),
        "from_calibration": [str(x) for x in args.from_calibration or []],
        "scheduler": str(args.scheduler or "local"),
        "units": units,
    }
    if spec is not None:
        rec["refused_draws"] = float(df.attrs.get("refused", 0.0))
    rec.update(describe(args, df.attrs.get("sampling")))
    return rec


def _continuous(args, p, spec, eskin):
    from ..studies.montecarlo import montecarlo

    client = _client(args.scheduler) if args.scheduler else None
    try:
        return montecarlo(
            args.n,
            params=p,
            uncertainty=spec,
            seed=args.seed,
            workers=args.workers,
            dt=args.dt,
            progress=args.progress,
            backend="dask" if client is not None else "local",
            client=client,
            eskin=eskin,
        )
    finally:
        if client is not None:
            client.close()


def run(args) -> int:
    p = load_params(args.config, args)
    spec = None
    if args.from_calibration:
        spec, p = _calibrated(args, p)
    sampling = sampling_from(args, p)
    eskin = (args.eskin_scale, args.eskin_bias)
    if eskin == (1.0, 0.0):
        eskin = None
    if sampling is not None:
        if args.scheduler or args.workers not in (None, 1):
            raise ValueError(
                "--sample-rate runs the sampled loop in this process: no --scheduler or --workers"
            )
        from ..sampled.montecarlo import sampled_montecarlo

        g, b = eskin or (1.0, 0.0)
        df = sampled_montecarlo(
            args.n,
            sampling,
            params=p,
            uncertainty=spec,
            seed=args.seed,
            dt=args.dt,
            eskin_scale=g,
            eskin_bias=b,
        )
    else:
        df = _continuous(args, p, spec, eskin)
    if args.output:
        from ..files import atomic_write
        from ..provenance import comment_block

        block = comment_block(_provenance(args, p, df, spec))
        with atomic_write(args.output) as tmp:
            with open(tmp, "w", encoding="utf-8", newline="") as f:
                f.write(block)
                df.to_csv(f)
    summary = _summary(df)
    if args.json:
        runs = [
            {"run": int(i), **{k: _clean(v) for k, v in row.items()}}
            for i, row in zip(df.index, df.to_dict("records"), strict=True)
        ]
        out = {"n": args.n, "seed": args.seed, "summary": summary, "runs": runs}
        if spec is not None:
            out["calibrated"] = {**spec.calibrated.to_dict(), "refused": df.attrs.get("refused")}
        print(json.dumps(out))
        return 0
    if sampling is not None:
        print(f"sampled loop: {sampling.describe()}")
    print(
        f"{summary['runs']} runs of {p.name!r} (seed {args.seed}): "
        f"{summary['failed']} without a steady state, {summary['unstable']} unstable at rest"
    )
    if spec is not None:
        d = spec.calibrated
        print(
            f"plant from the calibration ({'; '.join(d.sources)}): "
            + ", ".join(
                f"{k} = {m:.4g} +- {se:.2g}"
                for k, m, se in zip(d.names, d.mean, d.standard_errors, strict=True)
            )
            + f" jointly normal; {df.attrs.get('refused', 0.0):.1%} of the draws refused as "
            "non-physical"
        )
    print(f"{'metric':<28}{'mean':>11}{'std':>11}{'p05':>11}{'median':>11}{'p95':>11}{'max':>11}")
    units = {"saturation_time": "s", "alpha_hat_rmse": "rad", "alpha_hat_peak_error": "rad"}
    for m, s in summary.items():
        if not isinstance(s, dict):
            continue
        name = f"{m} ({units.get(m, 'N')})"
        print(
            f"{name:<28}"
            + "".join(f"{s[k]:11.4g}" for k in ("mean", "std", "p05", "p50"))
            + f"{s['p95']:11.4g}{s['max']:11.4g}"
        )
    return 0
