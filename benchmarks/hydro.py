"""What the unsteady wing costs on the compiled path, against the quasi-steady one.

Run ``python benchmarks/hydro.py [--repeat N] [--json PATH]`` (``benchmarks/run.py``
prints its first row as P9).  Each row times ``wingctl.simulate`` on the compiled
path (CasADi's Rosenbrock method as C; the loop is built and compiled once before,
with its ``Simulator``) in process CPU time, the median of ``--repeat`` runs after a
warm-up, for the same loop with the quasi-steady and with the unsteady wing
(``WingParams.hydro``), and their ratio.  The issue's budget: the unsteady plant
costs no more than 2x the quasi-steady one.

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


def cpu_time(loop, t, alpha, repeat: int) -> float:
    """Median process CPU time (s) of one compiled run of ``loop`` from its trim.

    With one BLAS thread: the process's CPU time counts every thread, and OpenBLAS's
    helpers spin after each numpy call (they made a quasi-steady run count twice the
    unsteady one's CPU time after a Monte Carlo batch in benchmarks/run.py).
    """
    sim = Simulator(loop_model(loop))
    inputs = _inputs(loop, alpha)
    with single_threaded_blas():
        wingctl.simulate(loop, t, inputs, "trim", simulator=sim)  # warm-up
        times = []
        for _ in range(repeat):
            c0 = time.process_time()
            wingctl.simulate(loop, t, inputs, "trim", simulator=sim)
            times.append(time.process_time() - c0)
    return statistics.median(times)


def ratio(make, t, alpha, repeat: int) -> tuple[float, float]:
    """(quasi-steady s, unsteady s) of the loop ``make(params)`` on (t, alpha)."""
    tq = cpu_time(make(wingctl.WingParams()), t, alpha, repeat)
    tu = cpu_time(make(wingctl.WingParams(hydro="unsteady")), t, alpha, repeat)
    return tq, tu


def main(argv=None) -> int:
    warnings.simplefilter("ignore", SaturationWarning)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=9, help="timed runs per row (median)")
    ap.add_argument("--json", metavar="PATH", help="write the rows as JSON")
    args = ap.parse_args(argv)
    print(f"wingctl {wingctl.__version__}, {os.cpu_count()} CPUs, process CPU time, median of "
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
