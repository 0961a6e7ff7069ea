"""``wingctl simulate``: run the wing on a measured or designed alpha(t) from a CSV file."""

from __future__ import annotations

import argparse
import secrets

import numpy as np

from ._main import add_config, add_hydro, add_lift_ref, load_params
from .options import OPTIONS, SEED_MAX, add_numeric, interval
from .outputs import add_force, add_input, add_output
from .sampling import add_sampling, describe, sampling_from

#: The simulation paths, the default first: wingctl.sim.engine.SOLVERS and "scipy" (kept
#: literal here: importing the engine would slow ``--help``; a test holds them equal).
SOLVER_CHOICES = ("rodas4", "rosenbrock", "cvodes", "scipy")

COLUMNS = ("t", "alpha", "alpha_hat", "theta", "theta_ref", "P", "P_cmd", "F_l")
#: SI unit of each output column.
UNITS = {
    "t": "s",
    "alpha": "rad",
    "alpha_hat": "rad",
    "theta": "rad",
    "theta_ref": "rad",
    "P": "Pa",
    "P_cmd": "Pa",
    "F_l": "N",
}

EPILOG = """\
output: a CSV with one row per input sample and the columns t,alpha,alpha_hat,
theta,theta_ref,P,P_cmd,F_l (s, rad, rad, rad, rad, Pa, Pa, N). It opens with a
comment block (lines starting with #) that records the provenance: wingctl's
version, the input file and its SHA-256, the configuration's name and the
SHA-256 of its values, the seed, every setting, and the unit of each column.
Remove each line's leading '# ' and the block is TOML
(wingctl.io.read_provenance reads it; wingctl's CSV readers skip it; pandas:
read_csv(path, comment='#')). Without --seed a random seed is drawn and
recorded: repeat a run exactly with --seed and the recorded value.
"""


def register(sub) -> None:
    p = sub.add_parser(
        "simulate",
        help="simulate the wing on an alpha(t) CSV file",
        description="Simulate the closed loop (or the wing at constant pressure) on the "
        "angle of attack alpha(t) of a CSV file and write every signal as CSV.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--alpha",
        required=True,
        metavar="FILE.csv",
        help="CSV with header t,alpha (s, rad), linearly interpolated; lines starting "
        "with # are skipped (required)",
    )
    add_input(p, "alpha", "--alpha")
    add_lift_ref(p)
    p.add_argument(
        "--mode",
        choices=("controlled", "constant-pressure"),
        default="controlled",
        help="the closed loop, or the wing at a held pressure without control "
        "(default controlled)",
    )
    add_numeric(
        p,
        "--pressure",
        default_text="the configuration's P_hold; only with --mode constant-pressure",
    )
    add_numeric(p, "--noise-std", default=0.0)
    add_numeric(p, "--noise-rate", default_text="one noise sample per input row")
    add_numeric(
        p,
        "--dropout",
        action="append",
        type=interval("--dropout"),
        default_text="none",
        what="e-skin dropout from T0 to T1 (repeatable): the observer predicts without "
        "correcting and the controller uses the estimate",
    )
    add_numeric(p, "--eskin-drift", default=0.0)
    add_numeric(p, "--seed", default_text="a fresh random seed, recorded in the output")
    p.add_argument(
        "--solver",
        choices=SOLVER_CHOICES,
        default=SOLVER_CHOICES[0],
        help="rodas4 (default): the compiled path, RODAS4 in C; rosenbrock: the same with "
        "CasADi's Rosenbrock method; cvodes: with SUNDIALS CVODES; scipy: python-control's "
        "input_output_response (LSODA)",
    )
    add_config(p)
    add_hydro(p)
    add_sampling(p)
    add_output(
        p,
        "-o",
        "--output",
        dest="output",
        metavar="OUT.csv",
        required=True,
        help="output CSV with a provenance comment block (see below; required)",
    )
    add_force(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ..disturbances.noise import eskin_drift, eskin_noise
    from ..io import read_time_series, write_columns
    from ..model.lift import lift_inverse
    from ..sim import simulate

    if args.noise_rate is not None and args.noise_std == 0:
        raise ValueError("--noise-rate needs --noise-std > 0")
    if args.pressure is not None and args.mode != "constant-pressure":
        raise ValueError("--pressure is only used with --mode constant-pressure")
    p = load_params(args.config, args)
    OPTIONS["--pressure"].check_config(args.pressure, p)
    sampling = sampling_from(args, p)
    data = read_time_series(args.alpha, "alpha")
    t, alpha = data["t"], data["alpha"]
    F_ref = p.F_ref if args.lift_ref is None else args.lift_ref
    seed = args.seed if args.seed is not None else secrets.randbelow(SEED_MAX + 1)
    noise = eskin_noise(t, args.noise_std, rate=args.noise_rate, seed=seed, dropouts=args.dropout)
    if args.eskin_drift:
        noise = noise + eskin_drift(t, args.eskin_drift)  # a dropout's NaN stays NaN
    scale, bias = args.eskin_scale, args.eskin_bias
    if sampling is not None:
        if args.mode != "controlled":
            raise ValueError(
                "--sample-rate runs the controlled loop; not with --mode constant-pressure"
            )
        from ..sampled import simulate_sampled

        resp = simulate_sampled(
            p, sampling, t, alpha, F_ref, eskin_scale=scale, eskin_bias=bias, noise=noise
        )
        t, alpha = resp.time, resp.signal("alpha")
    else:
        sys = _continuous_loop(p, args, scale, bias)
        inputs = {"alpha": alpha, "theta_noise": noise}
        if args.mode == "controlled":
            inputs["F_ref"] = F_ref
        resp = simulate(sys, t, inputs, initial_state="trim", solver=args.solver)
    y = dict(zip(resp.output_labels, resp.outputs, strict=True))
    if "theta_ref" not in y:
        # the uncontrolled wing has no controller: report the reference the lift
        # inversion would ask for at the estimated alpha
        y["theta_ref"] = lift_inverse(F_ref, y["alpha_hat"], p)
    cols = {"t": t, "alpha": alpha}
    cols.update({k: np.asarray(y[k]) for k in COLUMNS[2:]})
    rec = _provenance(args, p, F_ref, seed)
    rec.update(describe(args, sampling))
    if sampling is not None:
        rec["title"] = (
            "wingctl simulate output (sampled loop): one row per sample instant, SI units, "
            "angles in rad"
        )
    write_columns(args.output, cols, provenance=rec)
    return 0


def _continuous_loop(p, args, scale: float, bias: float):
    """The continuous loop of the mode, with the e-skin of the options (the default loops
    unchanged for the ideal e-skin)."""
    from ..blocks import eskin, pressure_hold
    from ..system import closed_loop, constant_pressure_loop, gust_loop
    from ..system.loops import _UNCONTROLLED_OUTPUTS, CLOSED_LOOP_OUTPUTS

    ideal = scale == 1.0 and bias == 0.0
    if args.mode == "controlled":
        if ideal:
            return closed_loop(p)
        sensor = eskin(p, scale=scale, bias=bias)
        return gust_loop(p, sensor=sensor, outputs=list(CLOSED_LOOP_OUTPUTS), name="closed_loop")
    if ideal:
        return constant_pressure_loop(p, P=args.pressure)
    held = pressure_hold(p.P_hold if args.pressure is None else args.pressure, p)
    return gust_loop(
        p,
        sensor=eskin(p, scale=scale, bias=bias),
        controller=held,
        outputs=list(_UNCONTROLLED_OUTPUTS),
        name="constant_pressure",
    )


def _provenance(args, p, F_ref: float, seed: int) -> dict:
    """What the output's comment block records (see :mod:`wingctl.provenance`)."""
    from ..provenance import config_sha256, file_sha256, wingctl_version

    rec = {
        "title": "wingctl simulate output: one row per input sample, SI units, angles in rad",
        "wingctl_version": wingctl_version(),
        "command": "simulate",
        "input": str(args.alpha),
        "input_sha256": file_sha256(args.alpha),
        "config": p.name,
        "config_file": "" if args.config is None else str(args.config),
        "config_sha256": config_sha256(p),
        "hydro": p.hydro,
        "seed": int(seed),
        "seed_generated": args.seed is None,
        "mode": args.mode,
        "lift_ref_N": float(F_ref),
    }
    if args.mode == "constant-pressure":
        rec["pressure_Pa"] = float(p.P_hold if args.pressure is None else args.pressure)
    rec["noise_std_rad"] = float(args.noise_std)
    if args.noise_rate is not None:
        rec["noise_rate_Hz"] = float(args.noise_rate)
    rec["dropouts_s"] = [[float(a), float(b)] for a, b in args.dropout]
    rec["eskin_drift_rad_s"] = float(args.eskin_drift)
    rec["solver"] = str(args.solver)
    rec["units"] = dict(UNITS)
    return rec
