"""Timings of wingctl's compiled path against a plain numpy/scipy baseline, and the batches.

Run ``python benchmarks/run.py [--json PATH] [--repeat N] [--quick]``.  Every
scenario is timed in one process: a warm-up run (which compiles the loop, once per
machine), then the median of ``--repeat`` (default 5) runs, the paths timed in turn.
The baseline, written below without python-control or wingctl's blocks, solves the
same problem: the same
equations (PCC wing with the closed-form mass series, actuator, EKF with its six
covariance states, saturated PI with back-calculation), the same inputs linearly
interpolated between the same samples, the same initial state, and tolerances rtol
1e-6 and atol 1e-6 times each state's typical size, with solve_ivp's LSODA and
max_step = the sample spacing.  Like most hand-written models it lets LSODA
difference its own Jacobian.

Columns: the compiled path (``wingctl.simulate``, RODAS4 in C on the loop's generated
right-hand side), the same groups integrated by CasADi's own Rosenbrock method as C
(``solver="rosenbrock"``) and by SUNDIALS CVODES through CasADi (``solver="cvodes"``),
python-control's own ``ct.input_output_response`` on the same loop (one run, on the
shorter scenarios), and the baseline; the ratio baseline / compiled; each path's
largest error in F_l (N) and alpha_hat (rad) against a converged solution (the
compiled path at rtol 1e-10).

The batches: P3, Monte Carlo gust runs over plant uncertainty on 2 worker processes;
P4, ``wingctl report`` in a fresh process; P5, the 100-point analysis envelope; P6,
the first ``wingctl simulate`` of a 20 s gust file in a fresh process with an empty
compilation cache (cold start, compilation included) and again with it filled; P7,
``wingctl --help``; P8, how long a Monte Carlo batch takes to stop after Ctrl-C; P9,
the closed loop with the unsteady wing against the quasi-steady one on the gusts
(wall clock, the two timed in turn; ``benchmarks/hydro.py`` has the other loops).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from bisect import bisect_left

import numpy as np
from scipy.integrate import solve_ivp

import wingctl
from wingctl.disturbances import gusts
from wingctl.disturbances.noise import eskin_noise
from wingctl.errors import SaturationWarning
from wingctl.model.mass import mass_series
from wingctl.model.stiffness import damping, tail_stiffness, tube_stiffness_poly
from wingctl.params import OBSERVER_TEST, STEP_TEST
from wingctl.sim import Simulator, state_scales
from wingctl.sim.threads import single_threaded_blas
from wingctl.system import loop_model, trim_state


# -- the baseline: one hand-written right-hand side ---------------------------------------
def baseline_rhs(p: wingctl.WingParams, t: np.ndarray, U: np.ndarray, controlled: bool):
    """f(t, x) of the closed loop (inputs F_ref, alpha, noise) or of the observer test
    (inputs P_cmd, alpha, noise), states in wingctl's order."""
    c = mass_series(p)
    k = np.arange(c.size, dtype=float)
    m0 = [float(v) for v in c[::-1]]
    m1 = [float(v) for v in (k[1:] * c[1:])[::-1]]
    m2 = [float(v) for v in (k[2:] * (k[2:] - 1.0) * c[2:])[::-1]]
    kw = tail_stiffness(p)
    a3, a2, a1, a0 = (float(v) for v in tube_stiffness_poly(p) * p.n_tubes)
    D, thn = damping(p), p.theta_nat
    tth, tal, t0 = p.tau_theta, p.tau_alpha, p.tau_0
    Fth, Fal, F0 = p.F_theta, p.F_alpha, p.F_0
    Q = p.Q
    q00, q01, q02, q11, q12, q22 = Q[0, 0], Q[0, 1], Q[0, 2], Q[1, 1], Q[1, 2], Q[2, 2]
    ir = 1.0 / p.R
    kp, ki, kt, Pmin, Pmax, taup = p.kp, p.ki, p.kt, p.P_min, p.P_max, p.tau_p
    T = t.tolist()
    r0, r1, r2 = U.tolist()
    last = len(T) - 1

    def mass(th):
        z = th * th
        M = Mz = Mzz = 0.0
        for a in m0:
            M = M * z + a
        for a in m1:
            Mz = Mz * z + a
        for a in m2:
            Mzz = Mzz * z + a
        return M, 2.0 * th * Mz, 2.0 * Mz + 4.0 * z * Mzz

    def rhs(tt, x):
        i = min(max(bisect_left(T, tt), 1), last)
        d = (tt - T[i - 1]) / (T[i] - T[i - 1])
        u0 = r0[i - 1] * (1.0 - d) + r0[i] * d
        al = r1[i - 1] * (1.0 - d) + r1[i] * d
        nz = r2[i - 1] * (1.0 - d) + r2[i] * d
        if controlled:
            P, th, thd, h0, h1, h2, s00, s01, s02, s11, s12, s22, Pi = x.tolist()
        else:
            P, th, thd, h0, h1, h2, s00, s01, s02, s11, s12, s22 = x.tolist()
        meas = th + nz
        nka = ((a3 * P + a2) * P + a1) * P + a0
        M, dM, _ = mass(th)
        acc = (
            -(
                0.5 * dM * thd * thd
                + kw * th
                + nka * (th - thn)
                + D * thd
                + (tth * th + tal * al + t0)
            )
            / M
        )
        Mh, dMh, d2Mh = mass(h0)
        ah = (
            -(
                0.5 * dMh * h1 * h1
                + kw * h0
                + nka * (h0 - thn)
                + D * h1
                + (tth * h0 + tal * h2 + t0)
            )
            / Mh
        )
        a_th = -((0.5 * d2Mh * h1 * h1 + kw + nka + tth) + ah * dMh) / Mh
        a_thd = -(dMh * h1 + D) / Mh
        a_al = -tal / Mh
        g0 = a_th * s00 + a_thd * s01 + a_al * s02
        g1 = a_th * s01 + a_thd * s11 + a_al * s12
        g2 = a_th * s02 + a_thd * s12 + a_al * s22
        e = meas - h0
        dx = [
            0.0,
            thd,
            acc,
            h1 + s00 * ir * e,
            ah + s01 * ir * e,
            s02 * ir * e,
            2.0 * s01 + q00 - s00 * s00 * ir,
            s11 + g0 + q01 - s00 * s01 * ir,
            s12 + q02 - s00 * s02 * ir,
            2.0 * g1 + q11 - s01 * s01 * ir,
            g2 + q12 - s01 * s02 * ir,
            q22 - s02 * s02 * ir,
        ]
        if controlled:
            theta_ref = (u0 - Fal * h2 - F0) / Fth
            v = kp * (theta_ref - meas) + Pi
            P_cmd = min(max(v, Pmin), Pmax)
            dx.append(ki * (theta_ref - meas) + kt * (P_cmd - v))
        else:
            P_cmd = u0
        dx[0] = (P_cmd - P) / taup
        return dx

    return rhs


def baseline(p, t, U, x0, controlled, atol, rtol=1e-6):
    """(F_l, alpha_hat) on t from solve_ivp + LSODA on the hand-written right-hand side."""
    rhs = baseline_rhs(p, t, U, controlled)
    sol = solve_ivp(
        rhs,
        (t[0], t[-1]),
        x0,
        method="LSODA",
        rtol=rtol,
        atol=atol,
        t_eval=t,
        max_step=float(np.min(np.diff(t))),
    )
    if not sol.success:
        raise RuntimeError(sol.message)
    return p.F_theta * sol.y[1] + p.F_alpha * U[1] + p.F_0, sol.y[5]


# -- scenarios ------------------------------------------------------------------------------
def _cases(quick: bool):
    p = wingctl.WingParams()
    dt = 0.01
    t = np.linspace(0.0, STEP_TEST.duration, round(STEP_TEST.duration / dt) + 1)
    steps = gusts.schedule(t, STEP_TEST.alpha_schedule)
    yield "steps (60 s)", p, "closed", t, {"F_ref": p.F_ref, "alpha": steps}, "trim"
    tg = gusts.PAPER_GUSTS.time(dt)
    yield (
        "four gusts (20.2 s)",
        p,
        "closed",
        tg,
        {
            "F_ref": p.F_ref,
            "alpha": gusts.PAPER_GUSTS.alpha(tg),
        },
        "trim",
    )
    spec = OBSERVER_TEST
    to = np.linspace(0.0, spec.duration, round(spec.duration / dt) + 1)
    yield (
        "observer test (80 s)",
        p,
        "observer",
        to,
        {
            "P_cmd": gusts.schedule(to, spec.P_cmd_schedule),
            "alpha": gusts.schedule(to, spec.alpha_schedule),
        },
        {
            "actuator_P": spec.P0,
            "wing_theta": spec.theta0,
            "observer_theta_hat": spec.theta_hat0,
            "observer_alpha_hat": spec.alpha_hat0,
        },
    )
    tn = t[: (201 if quick else 501)]
    noise = eskin_noise(tn, 1e-3, seed=1)
    yield (
        f"steps + e-skin noise ({tn[-1]:g} s)",
        p,
        "closed",
        tn,
        {
            "F_ref": p.F_ref,
            "alpha": steps[: tn.size],
            "theta_noise": noise,
        },
        "trim",
    )


def _median_time(fn, repeat):
    fn()  # warm-up (and the compilation, once per machine)
    times = []
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def _interleaved_medians(fns, repeat):
    """(median time, last result) of each function, timed in turn, round after round: the
    machine's speed drifts (a shared virtual machine, up to 2x within a minute), and
    interleaving puts each ratio's two sides in the same minutes."""
    out = [fn() for fn in fns]  # warm-up (and the compilation, once per machine)
    times = [[] for _ in fns]
    for _ in range(repeat):
        for i, fn in enumerate(fns):
            t0 = time.perf_counter()
            out[i] = fn()
            times[i].append(time.perf_counter() - t0)
    return [(statistics.median(ts), r) for ts, r in zip(times, out, strict=True)]


def _initial(loop, x0, U):
    if isinstance(x0, str):
        return trim_state(loop, U[:, 0])
    labels = list(loop.state_labels)
    x = wingctl.system.default_state(loop)
    for k, v in x0.items():
        x[labels.index(k)] = v
    return x


def time_scenarios(repeat: int, quick: bool, with_scipy: bool = True) -> list[dict]:
    rows = []
    for name, p, kind, t, inputs, x0 in _cases(quick):
        loop = wingctl.closed_loop(p) if kind == "closed" else wingctl.observer_test_loop(p)
        labels = loop.output_labels
        U = np.array([np.broadcast_to(inputs.get(k, 0.0), t.shape) for k in loop.input_labels])
        xinit = _initial(loop, x0, U)
        atol = 1e-6 * state_scales(loop)
        lm = loop_model(loop)
        sim = Simulator(lm)
        casadi_row = Simulator(lm, solver="rosenbrock")
        cvodes = Simulator(lm, solver="cvodes")

        def compiled(loop=loop, t=t, inputs=inputs, x0=xinit, sim=sim):
            return wingctl.simulate(loop, t, inputs, x0, simulator=sim)

        def rosenbrock(loop=loop, t=t, inputs=inputs, x0=xinit, sim=casadi_row):
            return wingctl.simulate(loop, t, inputs, x0, simulator=sim)

        def sundials(loop=loop, t=t, inputs=inputs, x0=xinit, sim=cvodes):
            return wingctl.simulate(loop, t, inputs, x0, simulator=sim)

        def base(p=p, t=t, U=U, xinit=xinit, kind=kind, atol=atol):
            return baseline(p, t, U, xinit, kind == "closed", atol)

        rep = max(1, repeat)
        timed = _interleaved_medians([compiled, rosenbrock, sundials, base], rep)
        (tc, rc), (tr, rr), (tv, rv), (tb, (Fb, ab)) = timed
        ts, rs = None, None
        if with_scipy and t[-1] <= 21.0:
            t0 = time.perf_counter()
            rs = wingctl.simulate(loop, t, inputs, xinit, solver="scipy")
            ts = time.perf_counter() - t0
        ref = wingctl.simulate(loop, t, inputs, xinit, rtol=1e-10)
        iF, ia = labels.index("F_l"), labels.index("alpha_hat")

        def err(a, b):
            return float(np.nanmax(np.abs(np.asarray(a) - np.asarray(b))))

        row = {
            "scenario": name,
            "compiled_s": tc,
            "rosenbrock_s": tr,
            "cvodes_s": tv,
            "scipy_s": ts,
            "baseline_s": tb,
            "speedup": tb / tc,
            "err_compiled_F_l": err(rc.outputs[iF], ref.outputs[iF]),
            "err_rosenbrock_F_l": err(rr.outputs[iF], ref.outputs[iF]),
            "err_cvodes_F_l": err(rv.outputs[iF], ref.outputs[iF]),
            "err_baseline_F_l": err(Fb, ref.outputs[iF]),
            "err_scipy_F_l": None if rs is None else err(rs.outputs[iF], ref.outputs[iF]),
            "err_compiled_alpha_hat": err(rc.outputs[ia], ref.outputs[ia]),
            "err_rosenbrock_alpha_hat": err(rr.outputs[ia], ref.outputs[ia]),
            "err_cvodes_alpha_hat": err(rv.outputs[ia], ref.outputs[ia]),
            "err_baseline_alpha_hat": err(ab, ref.outputs[ia]),
            "err_scipy_alpha_hat": None if rs is None else err(rs.outputs[ia], ref.outputs[ia]),
        }
        rows.append(row)
        print_row(row)
    return rows


# -- P5: linearisations with margins ------------------------------------------------------
def envelope_linearisation(params=None):
    """The 100-point linear-analysis envelope of wingctl.analysis (P5).

    5 lift references x 20 angles of attack across each full-rejection range: at
    every point the trim, one linearisation of the torn loop (exact Jacobians),
    margins at the pressure command and at the e-skin, bandwidths, gust rejection
    and the closed-loop, observer and covariance poles.
    """
    from wingctl.analysis import envelope

    env = envelope(wingctl.WingParams() if params is None else params)
    assert len(env.rows) == 100
    return env


def _f(v, w=9, d=3):
    return f"{v:{w}.{d}f}" if v is not None and math.isfinite(v) else " " * (w - 1) + "-"


def _e(v):
    return f"{v:9.1e}" if v is not None else "        -"


def print_row(r):
    keys = ("compiled_s", "rosenbrock_s", "cvodes_s", "scipy_s", "baseline_s")
    errs = (
        "err_baseline_F_l",
        "err_scipy_F_l",
        "err_cvodes_F_l",
        "err_rosenbrock_F_l",
        "err_compiled_F_l",
        "err_baseline_alpha_hat",
        "err_rosenbrock_alpha_hat",
        "err_compiled_alpha_hat",
    )
    print(
        f"{r['scenario']:<30}"
        + "".join(_f(r.get(k), 9, 4) for k in keys)
        + _f(r.get("speedup"), 8, 1)
        + " "
        + "".join(_e(r.get(k)) for k in errs),
        flush=True,
    )


HEADER = (
    f"{'scenario':<30}{'compiled':>9}{'casadi':>9}{'cvodes':>9}{'scipy':>9}{'baseline':>9}"
    f"{'b/comp':>8} {'F_l err: base':>14}{'scipy':>9}{'cvodes':>9}{'casadi':>9}{'comp':>9}"
    f"{'a_hat: base':>12}{'casadi':>9}{'comp':>9}"
)


def _wingctl(*argv, env=None, timeout=600):
    t0 = time.perf_counter()
    res = subprocess.run(
        [sys.executable, "-m", "wingctl.cli", *argv],
        capture_output=True,
        text=True,
        env=env,
        timeout=timeout,
    )
    if res.returncode != 0:
        raise RuntimeError(res.stderr)
    return time.perf_counter() - t0


def batches(args) -> list[dict]:
    rows = []

    def add(name, seconds, target, **extra):
        rows.append({"scenario": name, "seconds": seconds, "target": target, **extra})
        print(f"{name:<72}{seconds:9.2f} s   (target {target})", flush=True)

    from wingctl.studies.montecarlo import montecarlo

    n_mc = 1000 if args.quick else 10000
    montecarlo(4, workers=1, progress=False)  # warm-up: the compiled loop
    t0 = time.perf_counter()
    df = montecarlo(n_mc, workers=args.workers, seed=0, progress=False)
    add(
        f"P3: Monte Carlo, {n_mc} gust runs, {args.workers} worker processes",
        time.perf_counter() - t0,
        "10,000 in < 20 s",
        unstable_runs=int((~df["stable"].astype(bool)).sum()),
    )
    add("P5: the 100-point analysis envelope", _median_time(envelope_linearisation, 3)[0], "< 2 s")
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "gust.csv")
        tg = gusts.PAPER_GUSTS.time(0.01)
        np.savetxt(
            src,
            np.c_[tg, gusts.PAPER_GUSTS.alpha(tg)],
            delimiter=",",
            header="t,alpha",
            comments="",
        )
        env = dict(os.environ, WINGCTL_CACHE=os.path.join(tmp, "cache"))
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        cold = _wingctl("simulate", "--alpha", src, "-o", os.path.join(tmp, "a.csv"), env=env)
        warm = _wingctl("simulate", "--alpha", src, "-o", os.path.join(tmp, "b.csv"), env=env)
        add(
            "P6: first 'wingctl simulate' (20 s of gusts), empty cache, fresh process",
            cold,
            "< 5 s",
        )
        add("P6: the same with the compiled loop cached", warm, "-")
        add("P7: 'wingctl --help'", _wingctl("--help"), "< 1 s")
        add(
            "P4: 'wingctl report', fresh process",
            _wingctl("report", "-o", os.path.join(tmp, "r.pdf")),
            "< 60 s",
        )
        add("P8: Ctrl-C to exit of a running Monte Carlo batch", _interrupt_mc(tmp), "< 2 s")
    from hydro import LOOPS, ratio  # benchmarks/hydro.py, beside this script

    tg = gusts.PAPER_GUSTS.time(0.01)
    name = "closed loop, paper's observer"
    tq, tu = ratio(LOOPS[name], tg, gusts.PAPER_GUSTS.alpha(tg), max(3, args.repeat))
    add(
        f"P9: the unsteady wing, {name}, 20 s of gusts (x quasi-steady {tq:.4f} s)",
        tu,
        f"< 2x: {tu / tq:.2f}x",
        quasi_steady_s=tq,
        ratio=tu / tq,
    )
    return rows


def _interrupt_mc(tmp) -> float:
    """Seconds from SIGINT to the end of a `wingctl montecarlo` that is computing."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "wingctl.cli", "montecarlo", "--n", "100000", "--no-progress"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    time.sleep(8.0)  # start-up, then well into the batch
    t0 = time.perf_counter()
    os.killpg(proc.pid, signal.SIGINT)
    proc.wait(timeout=60)
    return time.perf_counter() - t0


def main(argv=None) -> int:
    # the gust scenarios saturate by design (the paper's 10.4 deg gusts); their warnings
    # say nothing about timing
    warnings.simplefilter("ignore", SaturationWarning)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", metavar="PATH", help="write the rows as JSON")
    ap.add_argument("--repeat", type=int, default=5, help="timed runs per scenario (median)")
    ap.add_argument("--quick", action="store_true", help="shorter noisy case, 1000 MC runs")
    ap.add_argument("--workers", type=int, default=2, help="Monte Carlo workers")
    ap.add_argument("--table-only", action="store_true", help="skip the batches")
    ap.add_argument("--no-scipy", action="store_true", help="skip python-control's own path")
    args = ap.parse_args(argv)
    print(
        f"wingctl {wingctl.__version__}, python {sys.version.split()[0]}, "
        f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}"
    )
    print(HEADER)
    # one BLAS thread for every path: on matrices of 13 x 13 OpenBLAS's helper threads gain
    # nothing and spin after each call, on the core the next timed run needs
    with single_threaded_blas():
        rows = time_scenarios(args.repeat, args.quick, not args.no_scipy)
    if not args.table_only:
        rows += batches(args)
    print(f"load average at the end {os.getloadavg()[0]:.2f}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
