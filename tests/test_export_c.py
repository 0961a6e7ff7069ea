"""The C export's machinery on a small step Function: strict C99, the demo's CSV contract,
dropouts, the directory policy (the sampled controller itself: tests/test_export.py)."""

from __future__ import annotations

import math
import re
import subprocess

import casadi as ca
import numpy as np
import pytest

from wingctl.cli import main
from wingctl.export import CompileError, c_compiler, compile_program, export_c
from wingctl.export.codegen import generate, silence_unused

RATE = 100.0


def _toy_step() -> ca.Function:
    """A first-order filter of theta with a NaN mask, a saturated command, an estimate.

    Enough structure for the export's machinery: a state, a dropout mask built as the
    sampled controller builds it (|theta| < inf is false for NaN), min/max, libm calls.
    """
    x = ca.SX.sym("x", 2)
    th, P, F = ca.SX.sym("theta_meas"), ca.SX.sym("P_meas"), ca.SX.sym("F_ref")
    valid = ca.fabs(th) < ca.inf
    y = ca.if_else(valid, th, x[0])
    T = 1.0 / RATE
    x_next = ca.vertcat(x[0] + T * 5.0 * (y - x[0]), x[1] + T * (F - ca.sin(x[0])))
    cmd = ca.fmin(ca.fmax(1e5 * x[0] + 0.1 * P + 1e3 * x[1], 0.0), 8e4)
    return ca.Function(
        "toy",
        [x, th, P, F],
        [x_next, cmd, ca.exp(-x[0]) * x[1]],
        ["x", "theta_meas", "P_meas", "F_ref"],
        ["x_next", "P_cmd", "alpha_hat"],
    )


X0 = [0.3, 0.0]


@pytest.fixture(scope="module")
def cc():
    if c_compiler() is None:
        pytest.skip("no C compiler (CC unset and no cc, gcc or clang on the PATH)")


@pytest.fixture(scope="module")
def toy_demo(cc, tmp_path_factory):
    d = tmp_path_factory.mktemp("toy") / "c"
    export_c(_toy_step(), X0, d, sample_rate_hz=RATE)
    return compile_program(d, "demo", opt="-O1")


def _run(exe, text: str) -> subprocess.CompletedProcess:
    return subprocess.run([exe], input=text, capture_output=True, text=True, timeout=30)


def _python(rows) -> np.ndarray:
    step, x = _toy_step(), np.array(X0)
    out = []
    for _, th, P, F in rows:
        x_next, cmd, a = step(x, th, P, F)
        x = np.array(x_next).ravel()
        out.append((float(cmd), float(a)))
    return np.array(out)


def _rows(n=60):
    t = np.arange(n) / RATE
    th = 0.3 + 0.05 * np.sin(7.0 * t)
    th[20:25] = np.nan  # a dropout
    return [(float(ti), float(thi), 5e4, 0.2) for ti, thi in zip(t, th, strict=True)]


def test_silence_unused_casts_only_the_unused_parameters():
    src = "static int f(const double** arg, double* w, int mem) {\n  return arg[0][0] > 0;\n}\n"
    out = silence_unused(src)
    assert "(void)w; (void)mem;" in out and "(void)arg" not in out


@pytest.mark.parametrize("float32", [False, True])
def test_generated_code_is_strict_c99_and_namespaced(cc, tmp_path, float32):
    code = generate(_toy_step(), "my_ctl", float32=float32)
    (tmp_path / f"{code.name}.c").write_text(code.source)
    (tmp_path / f"{code.name}.h").write_text(code.header)
    obj = tmp_path / "a.o"
    from wingctl.export.build import STRICT

    r = subprocess.run(
        [*c_compiler(), *STRICT, "-c", str(tmp_path / f"{code.name}.c"), "-o", str(obj)],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert ("float" if float32 else "double") in code.header
    # float code calls the float math functions only (no software double on an MCU)
    assert ("sinf(" in code.source) == float32 and ("expf(" in code.source) == float32
    assert not float32 or not re.search(r"(?<![\w.])(sin|exp|fabs|fmin|fmax)\(", code.source)
    nm = subprocess.run(["nm", "-g", "--defined-only", str(obj)], capture_output=True, text=True)
    if nm.returncode == 0:  # every external symbol is in the prefix's namespace
        names = [line.split()[-1] for line in nm.stdout.splitlines() if line.strip()]
        assert names and all(n.lstrip("_").startswith("my_ctl_casadi") for n in names), names


def test_demo_matches_the_function_with_a_header_comments_and_dropouts(toy_demo):
    rows = _rows()
    lines = ["# a comment", "t,theta_meas,P_meas,F_ref", ""]
    for t, th, P, F in rows:  # dropouts written both ways: nan and an empty field
        th_text = ("nan" if t < 0.22 else "") if math.isnan(th) else repr(th)
        lines.append(f"{t!r},{th_text},{P!r},{F!r}")
    r = _run(toy_demo, "\n".join(lines) + "\n")
    assert r.returncode == 0, r.stderr
    out = r.stdout.splitlines()
    assert out[0] == "t,P_cmd,alpha_hat" and len(out) == len(rows) + 1
    c = np.array([[float(v) for v in line.split(",")] for line in out[1:]])
    np.testing.assert_array_equal(c[:, 0], [r[0] for r in rows])  # t echoed
    py = _python(rows)
    # the same operations in the same order in C and in CasADi's virtual machine: equal
    # to rounding (the libm calls may differ in the last bit)
    np.testing.assert_allclose(c[:, 1:], py, rtol=1e-12, atol=1e-12 * np.abs(py).max())
    assert np.ptp(py[20:25, 0]) > 0  # the dropout changed the course (it was used)


BAD_ROWS = {
    "theta not a number": ("0.01,abc,5e4,0.2", "line 3: theta_meas is not a number"),
    "three fields": ("0.01,0.3,5e4", "line 3: expected 4 comma-separated fields"),
    "five fields": ("0.01,0.3,5e4,0.2,1", "line 3: expected 4 comma-separated fields"),
    "infinite pressure": ("0.01,0.3,inf,0.2", "line 3: P_meas must be finite"),
    "infinite curvature": ("0.01,-inf,5e4,0.2", "line 3: theta_meas must be finite or NaN"),
    "missing lift reference": ("0.01,0.3,5e4,", "line 3: F_ref must be finite"),
    "time jumps": ("0.05,0.3,5e4,0.2", "line 3: t steps by 0.05 s"),
}


@pytest.mark.parametrize("case", list(BAD_ROWS))
def test_a_malformed_row_stops_the_demo_with_one_line_and_status_2(toy_demo, case):
    row, message = BAD_ROWS[case]
    r = _run(toy_demo, f"t,theta_meas,P_meas,F_ref\n0,0.3,5e4,0.2\n{row}\n0.02,0.3,5e4,0.2\n")
    assert r.returncode == 2
    err = r.stderr.strip().splitlines()
    assert len(err) == 1 and message in err[0], r.stderr
    assert r.stdout.splitlines()[0] == "t,P_cmd,alpha_hat"
    assert len(r.stdout.splitlines()) == 2  # the good row before it, nothing after


def test_export_refuses_a_non_empty_directory_without_force(tmp_path):
    d = tmp_path / "c"
    d.mkdir()
    (d / "notes.txt").write_text("mine")
    with pytest.raises(FileExistsError, match="not empty; use --force"):
        export_c(_toy_step(), X0, d, sample_rate_hz=RATE)
    assert sorted(p.name for p in d.iterdir()) == ["notes.txt"]
    out = export_c(_toy_step(), X0, d, sample_rate_hz=RATE, force=True)
    assert (d / "notes.txt").read_text() == "mine"  # force replaces only its own files
    assert all((d / f).is_file() for f in out.files)
    (tmp_path / "file").write_text("")
    with pytest.raises(FileExistsError, match="not a directory"):
        export_c(_toy_step(), X0, tmp_path / "file", sample_rate_hz=RATE, force=True)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary left


def test_cli_refuses_a_non_empty_directory_before_any_work(tmp_path, capsys, monkeypatch):
    import wingctl.export.design

    def computed(*args, **kwargs):
        raise AssertionError("the export started before the directory was checked")

    monkeypatch.setattr(wingctl.export.design, "export_design", computed)
    d = tmp_path / "c"
    d.mkdir()
    (d / "x").write_text("")
    assert main(["export", "--c", str(d)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"wingctl: error: --c {d} exists and is not empty; use --force to overwrite it"]
    assert main(["export", "--c", str(tmp_path / "no" / "c")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_a_step_that_is_not_a_controller_is_refused_naming_the_signature(tmp_path):
    x = ca.SX.sym("x")
    f = ca.Function("f", [x], [x], ["x"], ["y"])
    with pytest.raises(ValueError, match="step must map"):
        export_c(f, [0.0], tmp_path / "c", sample_rate_hz=RATE)
    with pytest.raises(ValueError, match="x0 must be 2 finite values"):
        export_c(_toy_step(), [0.0, math.nan], tmp_path / "c", sample_rate_hz=RATE)
    with pytest.raises(ValueError, match="prefix"):
        export_c(_toy_step(), X0, tmp_path / "c", sample_rate_hz=RATE, prefix="2bad")
    assert not (tmp_path / "c").exists()


def test_compile_errors_carry_the_compilers_message(cc, tmp_path):
    export_c(_toy_step(), X0, tmp_path / "c", sample_rate_hz=RATE)
    (tmp_path / "c" / "wingctl_ctrl.c").write_text("int broken(;\n")
    with pytest.raises(CompileError, match=r"wingctl_ctrl\.c"):
        compile_program(tmp_path / "c", "demo", opt="-O0")


def test_the_makefile_builds_the_demo_and_the_bench(cc, tmp_path):
    import shutil

    if shutil.which("make") is None:
        pytest.skip("no make on the PATH")
    d = tmp_path / "c"
    export_c(_toy_step(), X0, d, sample_rate_hz=RATE)
    strict = "CFLAGS=-std=c99 -O0 -Wall -Wextra -pedantic -Werror"
    r = subprocess.run(["make", "-C", str(d), strict], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    rows = "".join(f"{k / RATE!r},0.3,5e4,0.2\n" for k in range(50))
    bench = subprocess.run(
        [d / "wingctl_ctrl_bench", "100000"], input=rows, capture_output=True, text=True
    )
    assert bench.returncode == 0 and float(bench.stdout) > 0  # ns per step
    demo = _run(d / "wingctl_ctrl_demo", rows)
    assert demo.returncode == 0 and len(demo.stdout.splitlines()) == 51
