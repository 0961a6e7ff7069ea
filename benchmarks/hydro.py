"""What the unsteady wing costs on the compiled path, against the quasi-steady one.

Run ``python benchmarks/hydro.py [--repeat N] [--json PATH]`` (``benchmarks/run.py``
prints its first row as P9).  Each row times ``wingctl.simulate`` on the compiled
path (RODAS4 in C; the loop is built and compiled once before,
with its ``Simulator``), for the same loop with the quasi-steady and with the
unsteady wing (``WingParams.hydro``), and their ratio: wall-clock medians of
``--repeat`` runs after a warm-up, the two loops timed in turn with one BLAS thread
(process CPU time, used before, counted helper threads and gave a 0.5x row).  The
issue's budget: the unsteady plant costs no more than 2x the quasi-steady one.

Rows: the actuated wing alone (the plant), the paper's closed loop (its
observer stays on the quasi-steady model), and the closed loop with the
observer given the unsteady model (seven estimated states, 28 covariance
states), each on the paper's gusts (20.2 s) and on the +-5 deg steps (60 s).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
import warnings

import numpy as np

import wingctl
from wingctl.disturbances.gusts import PAPER_GUSTS, schedule
from wingctl.errors import SaturationWarning
from wingctl.params import STEP_TEST
from wingctl.sim import Simulator
from wingctl.sim.threads import single_threaded_blas
from wingctl.system import loop_model

LOOPS = {
    "actuated wing": lambda p: wingctl.open_loop(p),
    "closed loop, paper's observer": lambda p: wingctl.closed_loop(p),
    "closed loop, unsteady observer": lambda p: wingctl.closed_loop(p, observer="unsteady"),
}


def _inputs(loop, alpha):
    if "F_ref" in loop.input_labels:
        return {"F_ref": 0.2, "alpha": alpha}
    return {"P_cmd": 53582.0, "alpha": alpha}


def _run(loop, t, alpha):
    """A function running ``loop`` on (t, alpha) from its trim, compiled and warmed."""
    sim = Simulator(loop_model(loop))
    inputs = _inputs(loop, alpha)

    def run():
        return wingctl.simulate(loop, t, inputs, "trim", simulator=sim)

    run()  # warm-up (and the compilation, once per machine)
    return run


def ratio(make, t, alpha, repeat: int) -> tuple[float, float]:
    """(quasi-steady s, unsteady s) of the loop ``make(params)`` on (t, alpha): medians of
    wall-clock times, the two timed in turn (the machine's speed drifts)."""
    runs = [
        _run(make(p), t, alpha)
        for p in (wingctl.WingParams(), wingctl.WingParams(hydro="unsteady"))
    ]
    times: list[list[float]] = [[], []]
    with single_threaded_blas():
        for _ in range(repeat):
            for k, run in enumerate(runs):
                c0 = time.perf_counter()
                run()
                times[k].append(time.perf_counter() - c0)
    return statistics.median(times[0]), statistics.median(times[1])


def main(argv=None) -> int:
    warnings.simplefilter("ignore", SaturationWarning)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=9, help="timed runs per row (median)")
    ap.add_argument("--json", metavar="PATH", help="write the rows as JSON")
    args = ap.parse_args(argv)
    print(f"wingctl {wingctl.__version__}, {os.cpu_count()} CPUs, wall clock, median of "
          f"{args.repeat}")  # fmt: skip
    tg = PAPER_GUSTS.time(0.01)
    ts = np.linspace(0.0, STEP_TEST.duration, round(STEP_TEST.duration / 0.01) + 1)
    cases = {
        "gusts": (tg, PAPER_GUSTS.alpha(tg)),
        "steps": (ts, schedule(ts, STEP_TEST.alpha_schedule)),
    }
    print(f"{'loop':<34}{'case':<8}{'quasi-steady ms':>16}{'unsteady ms':>13}{'ratio':>8}")
    rows = []
    for name, make in LOOPS.items():
        for case, (t, alpha) in cases.items():
            tq, tu = ratio(make, t, alpha, args.repeat)
            rows.append({"loop": name, "case": case, "quasi_steady_s": tq, "unsteady_s": tu,
                         "ratio": tu / tq})  # fmt: skip
            print(f"{name:<34}{case:<8}{1e3 * tq:16.2f}{1e3 * tu:13.2f}{tu / tq:8.2f}", flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
