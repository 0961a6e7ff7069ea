"""``wingctl tune``: tune the PI gains, the EKF's Q and the alpha leak for margins and gusts."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ._main import add_config, load_params
from .options import add_numeric
from .outputs import add_force, add_input, add_output

#: Exit status when no design meets the spec (a result, not an error).
INFEASIBLE = 3


def register(sub) -> None:
    p = sub.add_parser(
        "tune",
        help="tune the design (PI gains, EKF Q, alpha leak) for the spec's margins; "
        "minimise the gust RMSE",
        description="Search the paper's fixed structure (PI gains kp, ki; the EKF's Q with R "
        "fixed at the e-skin's noise; the leak T_alpha of the alpha model) for the lowest "
        "gust-lift RMSE ratio that meets the spec's disk margin, delay margin (beyond the "
        "latency and half a sample of hold) and e-skin scale range at every break, over the "
        "envelope; the best designs are then verified on the sampled loop (exact hold and "
        "latency). Writes the tuned configuration (with its [spec]) for every other command. "
        f"Exit status {INFEASIBLE}: no design meets the spec (the binding constraint is "
        "printed; --front and --figure are still written).",
    )
    add_config(p, "base wing configuration, TOML; its knobs are the paper's comparison")
    p.add_argument(
        "--spec",
        metavar="FILE",
        help="TOML with the [spec] table to meet (default: --config's [spec], else the "
        "defaults of docs/spec.md)",
    )
    add_input(p, "spec", "--spec")
    p.add_argument(
        "--alpha",
        action="append",
        metavar="CSV",
        help="gust set: a CSV with header t,alpha (s, rad); repeat for several "
        "(default: the paper's gusts)",
    )
    add_numeric(p, "--budget", default=320)
    add_numeric(p, "--seed", default=0, what="seed of the Sobol screen (same seed, same result)")
    add_numeric(p, "--workers", default_text="the CPU count")
    p.add_argument(
        "--no-leak",
        action="store_true",
        help="keep the configuration's T_alpha (default: tune it too)",
    )
    add_output(
        p, "-o", "--output", dest="output", metavar="TUNED.toml", required=True,
        help="the tuned configuration with its [spec] (not written when nothing is feasible)",
    )  # fmt: skip
    add_output(p, "--front", dest="front", metavar="FRONT.csv",
               help="every evaluated design as CSV, with its front membership")  # fmt: skip
    add_output(p, "--figure", dest="figure", metavar="FIG.png|svg",
               help="the Pareto front figure (RMSE ratio against e-skin disk margin)")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    add_force(p)
    p.set_defaults(func=run)


def _check(args) -> None:
    from ..errors import ParameterError

    if args.figure and Path(args.figure).suffix.lower() not in (".png", ".svg"):
        raise ParameterError(f"--figure {args.figure}: the file must end in .png or .svg")
    outs = [Path(x) for x in (args.output, args.front, args.figure) if x]
    for a in args.alpha or []:
        if not Path(a).is_file():
            raise ParameterError(f"--alpha {a}: no such file")
        for o in outs:
            if o.exists() and o.resolve() == Path(a).resolve():
                raise ParameterError(f"{o} is the input file of --alpha; refusing to overwrite")


def run(args) -> int:
    import os

    from ..design import DesignSpace, Setting, evaluator, tune
    from ..design.summary import result_json, text_lines, tuned_toml, write_front_csv
    from ..files import write_text
    from ..io import read_time_series
    from ..params.spec import DesignSpec

    _check(args)
    p = load_params(args.config, None)
    spec_file = args.spec or args.config
    spec = DesignSpec.from_toml(spec_file) if spec_file else DesignSpec()
    for a in args.alpha or []:
        read_time_series(a, "alpha")  # a malformed file fails here, before any work
    setting = Setting(
        params=p,
        spec=spec,
        space=DesignSpace(leak=not args.no_leak),
        alpha_files=tuple(str(Path(a).resolve()) for a in args.alpha or []),
    )
    workers = args.workers or os.cpu_count() or 1

    def say(msg: str) -> None:
        if not args.json:
            print(f"wingctl tune: {msg}", file=sys.stderr)

    r = tune(setting, args.budget, args.seed, workers, progress=say)
    if args.front:
        write_front_csv(r, args.front)
    if args.figure:
        _figure(r, args.figure)
    if r.chosen is not None:
        write_text(args.output, tuned_toml(r))
    if args.json:
        print(json.dumps(result_json(r), indent=1))
    else:
        shown = r.chosen if r.chosen is not None else r.closest
        static = evaluator(setting).static_scales(setting.space.apply(p, shown.values))
        print("\n".join(text_lines(r, static)))
        if r.chosen is not None:
            print(f"wrote {args.output}")
    return 0 if r.chosen is not None else INFEASIBLE


def _figure(r, path: str) -> None:
    from ..design.summary import feasible_points
    from ..files import atomic_write
    from ..plots.pareto import plot_pareto_front

    ratio, disk, ok = feasible_points(r)
    ch = None if r.chosen is None else (r.chosen.eskin_disk, r.chosen.rmse_ratio)
    fig = plot_pareto_front(
        ratio, disk, ok, r.front,
        paper=(r.paper.eskin_disk, r.paper.rmse_ratio), chosen=ch,
        disk_min=r.setting.spec.disk_margin_min, ratio_max=r.setting.spec.gust_rmse_ratio_max,
    )  # fmt: skip
    with atomic_write(path) as tmp:
        fig.savefig(tmp, format=Path(path).suffix.lower().lstrip("."), dpi=150)
