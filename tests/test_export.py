"""The exported C of the sampled controller matches the Python controller on a gust trace.

The trace is what the Python sampled simulation of the paper's design at 100 Hz
recorded at its sample instants through the first paper gust (e-skin curvature
with 1 mrad of noise and a 0.25 s dropout, measured pressure).  The compiled demo
and the Python step Function are fed the same rows from the same initial state,
so any difference is the C arithmetic's; the simulation's own commands and
estimates are checked too (the controller inside it is the same step, from the
same state).  The machinery on a small step is tested in tests/test_export_c.py.
"""

from __future__ import annotations

import math
import subprocess

import numpy as np
import pytest

from wingctl import WingParams
from wingctl.cli import main
from wingctl.export import Provenance, c_compiler, compile_program, export_c
from wingctl.export.codegen import generate
from wingctl.export.design import initial_state
from wingctl.provenance import config_sha256
from wingctl.sampled import Sampling, controller_step, simulate_sampled

RATE = 100.0
DURATION = 5.0  # the first paper gust (3.556 s, from 0.5 s) and the recovery after it
DROPOUT = (1.2, 1.45)  # s: 25 samples without e-skin, as the gust rises
NOISE_STD = 1e-3  # rad of e-skin noise, seeded


@pytest.fixture(scope="module")
def design():
    params, sampling = WingParams(), Sampling(RATE)
    ctrl = controller_step(params, sampling)
    return params, sampling, ctrl, initial_state(ctrl, params)


@pytest.fixture(scope="module")
def recorded(design):
    """(rows t, theta_meas, P_meas, F_ref; the simulation's P_cmd, alpha_hat)."""
    from wingctl.disturbances.gusts import PAPER_GUSTS

    params, sampling, _, _ = design
    t = np.round(np.arange(0.0, DURATION + 1e-9, 1.0 / RATE), 10)
    noise = np.random.default_rng(12).normal(0.0, NOISE_STD, t.size)
    noise[(t >= DROPOUT[0]) & (t < DROPOUT[1])] = np.nan  # dropped samples
    alpha = PAPER_GUSTS.replace(lead=0.5).alpha(t)
    r = simulate_sampled(params, sampling, t, alpha, params.F_ref, noise=noise)
    rows = np.column_stack(
        [t, r.signal("theta_meas"), r.signal("P"), np.full(t.size, params.F_ref)]
    )
    return rows, np.column_stack([r.signal("P_cmd"), r.signal("alpha_hat")])


@pytest.fixture(scope="module")
def trace(recorded):
    return recorded[0]


@pytest.fixture(scope="module")
def python_outputs(design, trace):
    """P_cmd and alpha_hat of the Python step, sample by sample."""
    _, _, ctrl, x0 = design
    x, out = np.array(x0, float), []
    for _, th, P, F in trace:
        x_next, P_cmd, alpha_hat = ctrl.step(x, th, P, F)
        x = np.array(x_next, float).ravel()
        out.append((float(P_cmd), float(alpha_hat)))
    return np.array(out)


@pytest.fixture(scope="module")
def demos(design, tmp_path_factory):
    """The demo compiled in double and in float: {float32: executable}."""
    from concurrent.futures import ThreadPoolExecutor

    if c_compiler() is None:
        pytest.skip("no C compiler (CC unset and no cc, gcc or clang on the PATH)")
    params, _, ctrl, x0 = design
    dirs = {}
    for float32 in (False, True):
        d = tmp_path_factory.mktemp("float32" if float32 else "float64") / "c"
        export_c(
            ctrl.step_fold,  # what export_design exports: the substep folded, not unrolled
            x0,
            d,
            sample_rate_hz=RATE,
            float32=float32,
            provenance=Provenance.of(params),
            state_labels=ctrl.state_labels,
        )
        dirs[float32] = d
    # -O2, what the Makefile builds (ISO C mode: no contraction into FMA, no excess
    # precision on x86-64, so -O0 gives the same numbers); both at once
    with ThreadPoolExecutor(2) as pool:
        exes = pool.map(lambda d: compile_program(d, "demo", opt="-O2"), dirs.values())
        return dict(zip(dirs, exes, strict=True))


def _run(exe, trace) -> np.ndarray:
    text = "t,theta_meas,P_meas,F_ref\n" + "".join(
        f"{t!r},{'nan' if math.isnan(th) else repr(th)},{P!r},{F!r}\n"
        for t, th, P, F in trace.tolist()
    )
    r = subprocess.run([exe], input=text, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "t,P_cmd,alpha_hat" and len(lines) == len(trace) + 1
    return np.array([[float(v) for v in line.split(",")] for line in lines[1:]])


def _relative_error(c: np.ndarray, py: np.ndarray) -> np.ndarray:
    """Largest |C - Python| of each column over the column's largest |Python| value.

    Relative to the signal's size, not pointwise: alpha_hat crosses zero.
    """
    return np.max(np.abs(c - py), axis=0) / np.max(np.abs(py), axis=0)


def test_the_trace_exercises_the_controller(design, trace, python_outputs):
    params = design[0]
    P_cmd, alpha_hat = python_outputs.T
    assert np.ptp(alpha_hat) > math.radians(5)  # the gust is estimated
    assert np.ptp(P_cmd) > 0.5 * (params.P_max - params.P_min)  # and rejected
    assert np.any(P_cmd == params.P_min) and np.any(P_cmd == params.P_max)  # both limits
    assert np.isnan(trace[:, 1]).sum() == 25


def test_the_step_from_the_initial_state_is_the_simulations_controller(recorded, python_outputs):
    # the C's initial state (wingctl_ctrl_init) is where the simulation's controller
    # starts: replayed from it, the step gives the simulation's commands and estimates
    # (to the Newton tolerance of the trims, far below the C tolerance)
    err = _relative_error(python_outputs, recorded[1])
    assert np.all(err <= 1e-12), err


def test_the_folded_step_is_the_python_step_and_holds_one_substep(design, trace):
    # the C is generated from step_fold (the RK4 substep once, called `substeps` times);
    # Python evaluates its expansion, step: the same operations, so bit for bit equal
    _, _, ctrl, x0 = design
    x = np.array(x0, float)
    for _, th, P, F in trace[::10]:
        a = [np.array(v, float).ravel() for v in ctrl.step(x, th, P, F)]
        b = [np.array(v, float).ravel() for v in ctrl.step_fold(x, th, P, F)]
        for u, v in zip(a, b, strict=True):
            np.testing.assert_array_equal(u, v)
        x = a[0]
    code = generate(ctrl.step_fold, "wingctl_ctrl")
    assert code.source.count("/* wingctl_rk4_substep:") == 1  # defined once
    # unrolled, the 25 substeps were 0.7 MB of C; folded, the substep's ~1100 lines once
    assert ctrl.substeps == 25 and len(code.source) < 100_000


@pytest.mark.parametrize(
    "float32, rtol",
    [
        # double: the same operations in the same order as CasADi's virtual machine
        # (bit-identical on x86-64 with glibc); 1e-9 leaves room for another libm's last
        # bit, which the EKF does not grow (its error dynamics contract)
        (False, 1e-9),
        # float (eps 6e-8): measured 3.6e-5 on P_cmd and 1.7e-5 on alpha_hat.  Rounding the
        # inputs alone costs 5e-6; the rest is float arithmetic in the predicted curvature
        # (about 15 ulps of 0.47 rad), which the update turns into alpha_hat error through
        # 1 / a_alpha = 12 (alpha moves the curvature weakly: the update's condition,
        # docs/export.md) and into P_cmd through kp F_alpha / F_theta = 7.8e5 Pa/rad:
        # 5.5e-6 rad of alpha_hat is 4.3 Pa of 80 kPa.  The tolerance holds while the
        # prediction stays within about 25 ulps
        (True, 1e-4),
    ],
    ids=["float64", "float32"],
)
def test_the_c_matches_the_python_step_on_a_gust_trace(
    demos, trace, recorded, python_outputs, float32, rtol
):
    c = _run(demos[float32], trace)
    np.testing.assert_array_equal(c[:, 0], trace[:, 0])
    err = _relative_error(c[:, 1:], python_outputs)
    assert np.all(err <= rtol), dict(zip(("P_cmd", "alpha_hat"), err, strict=True))
    assert np.all(_relative_error(c[:, 1:], recorded[1]) <= rtol)  # the simulation's too


def test_cli_exports_the_configurations_design(tmp_path, capsys, params):
    d = tmp_path / "c"
    argv = ["export", "--c", str(d), "--sample-rate", "200", "--latency", "0.005", "--float32"]
    assert main(argv) == 0
    assert capsys.readouterr().out.strip() == str(d)
    header = (d / "wingctl_ctrl.h").read_text()
    assert "typedef float wingctl_ctrl_real;" in header
    assert "#define WINGCTL_CTRL_SAMPLE_RATE_HZ 200.0" in header
    assert "#define WINGCTL_CTRL_LATENCY_S 0.005" in header
    assert config_sha256(params) in header
    assert sorted(p.name for p in d.iterdir()) == sorted(
        [
            "Makefile",
            "README.txt",
            "wingctl_ctrl.c",
            "wingctl_ctrl.h",
            "wingctl_ctrl_bench.c",
            "wingctl_ctrl_casadi.c",
            "wingctl_ctrl_casadi.h",
            "wingctl_ctrl_demo.c",
        ]
    )
    assert main(["export", "--c", str(d)]) == 2  # not empty now (--force: test_export_c)
    assert "use --force" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["--sample-rate", "0"], "--sample-rate = 0.0 Hz is outside the valid range"),
        (["--sample-rate", "-5"], "--sample-rate = -5.0 Hz is outside"),
        (["--sample-rate", "1"], "sample rate = 1 Hz is outside its valid range"),
        (["--latency", "-0.01"], "--latency = -0.01 s is outside the valid range"),
    ],
)
def test_cli_bad_timing_exits_2_with_one_line(tmp_path, capsys, argv, fragment):
    assert main(["export", "--c", str(tmp_path / "c"), *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("wingctl: error: ") and fragment in err[0], err
    assert not (tmp_path / "c").exists()
