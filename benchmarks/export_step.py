"""Time per step of the exported C controller, against the Python step it is generated from.

Exports the paper's design at 100 Hz (``wingctl.export.export_design``, the
code ``wingctl export --c`` writes), compiles its benchmark program
(``wingctl_ctrl_bench.c``) with the system's C compiler at ``-O2``, and runs
``--steps`` steps over a gust trace of the Python sampled simulation (the
rows restart, with the controller, at the trace's end).  The C time is the
C library's ``clock()`` around the loop, divided by the steps.  The Python
step is the same CasADi Function called from Python, once per sample (what
``simulate_sampled`` does), timed by ``time.perf_counter`` over the trace;
also through CasADi's buffer interface (no argument conversion), the fastest
way to call it from Python.

Run: ``python benchmarks/export_step.py [--steps N] [--float32] [--opt -O2]``
(about a minute: compiling the generated file at -O2 takes most of it).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def trace(params, sampling, duration: float = 8.0) -> np.ndarray:
    """Rows t, theta_meas, P_meas, F_ref of the Python sampled loop on the paper's gusts."""
    from wingctl.disturbances.gusts import PAPER_GUSTS
    from wingctl.sampled import simulate_sampled

    t = np.arange(0.0, duration + 1e-9, sampling.period_s)
    alpha = PAPER_GUSTS.alpha(t)
    r = simulate_sampled(params, sampling, t, alpha, params.F_ref)
    return np.column_stack(
        [t, r.signal("theta_meas"), r.signal("P"), np.full(t.size, params.F_ref)]
    )


def python_step_times(ctrl, x0, rows: np.ndarray) -> tuple[float, float]:
    """(Function call, buffer call): mean seconds per step of the Python step on rows."""
    step = ctrl.step
    x = np.array(x0, float)
    t0 = time.perf_counter()
    for _, th, P, F in rows:
        x = np.array(step(x, th, P, F)[0]).ravel()
    call = (time.perf_counter() - t0) / len(rows)
    buf, run = step.buffer()
    xa, xn = np.array(x0, float), np.zeros(len(x0))
    ins = [np.zeros(1) for _ in range(3)]
    outs = [np.zeros(1), np.zeros(1)]
    buf.set_arg(0, memoryview(xa))
    for i, a in enumerate(ins):
        buf.set_arg(i + 1, memoryview(a))
    buf.set_res(0, memoryview(xn))
    for i, a in enumerate(outs):
        buf.set_res(i + 1, memoryview(a))
    t0 = time.perf_counter()
    for _, th, P, F in rows:
        ins[0][0], ins[1][0], ins[2][0] = th, P, F
        run()
        xa[:] = xn
    return call, (time.perf_counter() - t0) / len(rows)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=2_000_000, help="C steps to time")
    ap.add_argument("--float32", action="store_true", help="export in single precision")
    ap.add_argument("--opt", default="-O2", help="optimisation flag (default -O2)")
    ap.add_argument("--json", metavar="PATH", help="also write the numbers as JSON")
    a = ap.parse_args()

    from wingctl import WingParams
    from wingctl.export import c_compiler, compile_program
    from wingctl.export.design import export_design, initial_state
    from wingctl.sampled import Sampling, controller_step

    if c_compiler() is None:
        print("no C compiler (set CC or install cc)", file=sys.stderr)
        return 2
    params, sampling = WingParams(), Sampling(100.0)
    ctrl = controller_step(params, sampling)
    x0 = initial_state(ctrl, params)
    rows = trace(params, sampling)
    with tempfile.TemporaryDirectory(prefix="wingctl-export-bench-") as d:
        out = Path(d) / "c"
        export_design(params, sampling, out, float32=a.float32)
        t0 = time.perf_counter()
        exe = compile_program(out, "bench", opt=a.opt)
        t_compile = time.perf_counter() - t0
        text = "".join(",".join(repr(v) for v in r) + "\n" for r in rows.tolist())
        r = subprocess.run(
            [str(exe), str(a.steps)], input=text, capture_output=True, text=True, check=True
        )
        c_ns = float(r.stdout.strip())
        size = (out / "wingctl_ctrl_casadi.c").stat().st_size
    call, buffered = python_step_times(ctrl, x0, rows)
    res = {
        "c_ns_per_step": c_ns,
        "python_call_ns_per_step": 1e9 * call,
        "python_buffer_ns_per_step": 1e9 * buffered,
        "ratio_call_over_c": 1e9 * call / c_ns,
        "ratio_buffer_over_c": 1e9 * buffered / c_ns,
        "compile_s": t_compile,
        "generated_c_bytes": size,
        "steps": a.steps,
        "real": "float" if a.float32 else "double",
        "opt": a.opt,
        "compiler": " ".join(c_compiler()),
        "rk4_substeps": ctrl.substeps,
    }
    print(f"C step ({res['real']}, {a.opt}): {c_ns:.0f} ns/step")
    print(
        f"Python step, Function call: {res['python_call_ns_per_step']:.0f} ns/step "
        f"({res['ratio_call_over_c']:.0f}x the C)"
    )
    print(
        f"Python step, buffer call:   {res['python_buffer_ns_per_step']:.0f} ns/step "
        f"({res['ratio_buffer_over_c']:.1f}x the C)"
    )
    print(
        f"compile {t_compile:.1f} s of {size / 1e3:.0f} kB of generated C; "
        f"{ctrl.substeps} RK4 substeps per period"
    )
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
