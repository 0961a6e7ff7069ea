"""Stage 3's speed: a 60 s series at 100 Hz with three free parameters (issue 13: < 10 s).

Measures ``wingctl.calibrate.calibrate_dynamics`` on a series like the worked
example's (examples/calibration: the same wing and staircase of commands, 60 s at
100 Hz, theta with 1 mrad and P with 300 Pa of noise, 6001 samples) but with an
e-skin of scale 0.93 and no bias, so that d, tau_p and the e-skin's scale are the
three free parameters, for both ways of taking the sensitivities:

- ``ad``: the variational equations (wingctl.sim.sensitivity), integrated with the
  state by the compiled path (RODAS4 in C);
- ``fd``: central differences on the compiled path (two runs per parameter).

"cold" runs in a fresh process with an empty compile cache (the C code of the
bench loop and of its sensitivity model is generated and compiled), "warm" with
the cache filled, as every later run on the machine.  The whole command
(``wingctl calibrate dynamics``, interpreter start included) is timed too.

Run: ``python benchmarks/calibrate_dynamics.py`` (about a minute).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FREE = "d,tau_p,eskin_scale"

_CHILD = """
import time, warnings, json, sys
t0 = time.perf_counter()
from wingctl import WingParams
from wingctl.calibrate import calibrate_dynamics
warnings.simplefilter("ignore")
t1 = time.perf_counter()
p = WingParams.from_toml(sys.argv[4]).replace(d=0.1, tau_p=1.0)
res = calibrate_dynamics(sys.argv[1], p, free=sys.argv[2], sensitivities=sys.argv[3])
t2 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "calibrate": t2 - t1,
                  "estimates": list(map(float, res.fit.estimates))}))
"""


def _data(d: Path) -> tuple[Path, Path]:
    """The series and its wing (the worked example's truth), written to ``d``."""
    import importlib.util

    from wingctl.calibrate import step_command, synthetic_series
    from wingctl.io import write_columns

    spec = importlib.util.spec_from_file_location(
        "make_data", ROOT / "examples" / "calibration" / "make_data.py"
    )
    ex = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ex)
    wing = ex.true_dynamic_wing()
    t, P = step_command(ex.SERIES_LEVELS, ex.SERIES_HOLD, ex.SERIES_DT, t_first=ex.SERIES_REST)
    cols = synthetic_series(wing, t, P, eskin_scale=0.93, noise=ex.SERIES_NOISE, rng=7)
    write_columns(d / "series.csv", cols)
    (d / "wing.toml").write_text(wing.to_toml())
    return d / "series.csv", d / "wing.toml"


def _child(sens: str, cache: str, series: Path, wing: Path) -> dict:
    env = dict(os.environ, WINGCTL_CACHE=cache)
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, str(series), FREE, sens, str(wing)],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def _cli(cache: str, series: Path, wing: Path) -> float:
    env = dict(os.environ, WINGCTL_CACHE=cache)
    wingctl = Path(sys.executable).parent / "wingctl"
    t0 = time.perf_counter()
    subprocess.run(
        [
            str(wingctl),
            "calibrate",
            "dynamics",
            "--series",
            str(series),
            "--free",
            FREE,
            "--config",
            str(wing),
        ],
        capture_output=True,
        env=env,
        check=False,
    )
    return time.perf_counter() - t0


def main() -> None:
    rows = []
    work = tempfile.TemporaryDirectory()
    series, wing = _data(Path(work.name))
    for sens in ("ad", "fd"):
        with tempfile.TemporaryDirectory() as cache:
            cold = _child(sens, cache, series, wing)
            warm = min(
                (_child(sens, cache, series, wing) for _ in range(3)),
                key=lambda r: r["calibrate"],
            )
        rows.append({"sensitivities": sens, "cold": cold["calibrate"], "warm": warm["calibrate"]})
        print(
            f"{sens}: calibrate_dynamics {cold['calibrate']:.2f} s cold (compiling), "
            f"{warm['calibrate']:.2f} s warm (best of 3); import {warm['import']:.2f} s"
        )
        print(f"   estimates {warm['estimates']} (truth 0.15, 0.8, 0.93)")
    with tempfile.TemporaryDirectory() as cache:
        cold_cli = _cli(cache, series, wing)
        warm_cli = min(_cli(cache, series, wing) for _ in range(3))
    print(
        f"wingctl calibrate dynamics (whole command): {cold_cli:.2f} s cold, {warm_cli:.2f} s warm"
    )
    print(json.dumps({"rows": rows, "cli_cold": cold_cli, "cli_warm": warm_cli}))
    print(f"load average during the run: {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    work.cleanup()


if __name__ == "__main__":
    main()
