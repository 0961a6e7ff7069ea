"""The sensor-reality options of the CLI: --sample-rate, --latency, --eskin-scale, --eskin-bias."""

import json
from pathlib import Path

import numpy as np
import pytest

from wingctl.cli import main
from wingctl.io import read_columns


@pytest.fixture
def alpha_file(tmp_path):
    t = np.round(np.arange(0, 3.0 + 1e-9, 0.01), 2)
    a = np.where(t >= 1.0, 0.03, 0.0)
    path = tmp_path / "alpha.csv"
    rows = "".join(f"{float(x)!r},{float(y)!r}\n" for x, y in zip(t, a, strict=True))
    path.write_text("t,alpha\n" + rows)
    return path


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--sample-rate", "0"], "--sample-rate"),
        (["--sample-rate", "-100"], "--sample-rate"),
        (["--sample-rate", "5"], "sample rate = 5 Hz"),  # below the design's 7.06 Hz
        (["--sample-rate", "100", "--latency", "-0.01"], "--latency"),
        (["--eskin-scale", "0"], "--eskin-scale"),
        (["--latency", "0.01"], "--latency needs --sample-rate"),
    ],
)
def test_bad_sampling_input_is_one_line_and_exit_2(args, needle, alpha_file, tmp_path, capsys):
    out = tmp_path / "o.csv"
    assert main(["simulate", "--alpha", str(alpha_file), "-o", str(out), *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err
    assert not out.exists()


def test_simulate_sampled_writes_one_row_per_sample(alpha_file, tmp_path):
    out = tmp_path / "o.csv"
    argv = ["simulate", "--alpha", str(alpha_file), "-o", str(out), "--seed", "1"]
    assert main([*argv, "--sample-rate", "50", "--latency", "0.03"]) == 0
    text = [ln for ln in out.read_text().splitlines() if not ln.startswith("#")]
    cols = read_columns(out, text[0].split(","))
    np.testing.assert_allclose(np.diff(cols["t"]), 0.02, atol=1e-12)  # the sample period
    # the loop rejects the 0.03 rad gust: back near the reference 2 s after it
    assert abs(cols["F_l"][-1] - 0.2) < 5e-3
    assert "sample_rate_Hz = 50.0" in out.read_text()


def test_eskin_bias_acts_on_the_continuous_loop(alpha_file, tmp_path):
    """1 mrad of bias moves the steady lift by about -14 mN (the sensor budget, N-notes)."""
    out = tmp_path / "o.csv"
    argv = ["simulate", "--alpha", str(alpha_file), "-o", str(out), "--seed", "1"]
    assert main([*argv, "--eskin-bias", "0.001"]) == 0
    text = [ln for ln in out.read_text().splitlines() if not ln.startswith("#")]
    F0 = read_columns(out, text[0].split(","))["F_l"][0]
    assert F0 - 0.2 == pytest.approx(-0.0139, abs=1e-3)


def test_analyse_sampled_margins_per_break(capsys):
    assert main(["analyse", "--sample-rate", "100", "--latency", "0.02", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)["sampled"]
    assert d["stable"] and d["spectral_radius"] < 1
    assert set(d["margins"]) == {"P_cmd", "theta_meas", "P_meas"}
    m = d["margins"]["theta_meas"]
    assert m["dt_s"] == 0.01
    # the static lower end does not move; the upper end falls with the latency (S4)
    assert m["gain_range"][0] == pytest.approx(0.9505, abs=1e-4)
    assert 1.0 < m["gain_range"][1] < 2.168


def test_montecarlo_sampled_runs(capsys):
    assert main(["montecarlo", "--n", "2", "--sample-rate", "100", "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert "sampled loop: 100 Hz, latency 0 ms" in out
    assert "2 runs" in out


@pytest.mark.parametrize(
    "argv",
    [
        ["report", "--sample-rate", "0"],
        ["montecarlo", "--latency", "-1"],
        ["analyse", "--eskin-scale", "-1"],
        ["analyse", "--sample-rate", "3"],
    ],
)
def test_every_command_refuses_bad_sampling(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("wingctl: error:"), err


@pytest.mark.parametrize("g", [0.9, 1.1])
def test_the_tuned_config_stays_stable_at_the_specs_corners_and_the_paper_s_does_not(g, tmp_path):
    """Issue 12: ``wingctl simulate`` on the tuned configuration at the spec's worst corners
    (100 Hz, 20 ms, e-skin slope 10 % off about the trim: g theta + (1 - g) theta*) settles
    after a gust step; the paper's design at g = 0.9 is below its static limit 0.95 (L4)
    and runs away to a pressure limit."""
    from wingctl.model.statics import trim
    from wingctl.params import WingParams

    theta_star = trim(0.2, 0.0, WingParams()).theta  # both designs trim here (same wing)
    t = np.round(np.arange(0, 30.0 + 1e-9, 0.01), 2)
    a = np.where(t >= 1.0, 0.03, 0.0)
    src = tmp_path / "alpha.csv"
    src.write_text(
        "t,alpha\n" + "".join(f"{x:.2f},{y!r}\n" for x, y in zip(t, a.tolist(), strict=True))
    )
    corner = ["--sample-rate", "100", "--latency", "0.02", "--eskin-scale", str(g)]
    corner += ["--eskin-bias", repr(float((1.0 - g) * theta_star))]
    runs = {}
    tuned_toml = str(Path(__file__).resolve().parents[1] / "examples" / "tuned_100hz.toml")
    for name, config in (("tuned", tuned_toml), ("paper", None)):
        out = tmp_path / f"{name}.csv"
        argv = ["simulate", "--alpha", str(src), "-o", str(out), "--seed", "0", *corner]
        assert main(argv + (["--config", config] if config else [])) == 0
        text = [ln for ln in out.read_text().splitlines() if not ln.startswith("#")]
        runs[name] = read_columns(out, text[0].split(","))
    tuned = runs["tuned"]
    late = tuned["t"] >= 25.0
    # settled: the last 5 s move less than 1 mN and the pressure is off its limits
    assert np.ptp(tuned["F_l"][late]) < 1e-3
    assert 0.0 < tuned["P_cmd"][-1] < 80000.0
    paper_P = runs["paper"]["P_cmd"]
    if g < 0.95:
        assert paper_P[-1] in (0.0, 80000.0)  # ran away to a limit
    else:
        assert 0.0 < paper_P[-1] < 80000.0  # 1.1 is inside its range [0.975, 1.45]


def test_eskin_drift_is_a_growing_bias_and_the_budget_says_when_it_breaks(tmp_path, capsys):
    """A drift of r rad/s is a bias r t (disturbances.eskin_drift). A ramp through a stable
    loop comes out as a ramp of the same slope times the DC gain once the transients have
    died (the slowest closed-loop mode is -1 rad/s: after 10 s they are below e^-10), so
    the lift falls at the budget's -14.6 mN per mrad (L7) times r; and analyse says when
    the bias leaves its budget's range."""
    from wingctl.disturbances.noise import eskin_drift

    np.testing.assert_allclose(eskin_drift([1.0, 2.0, 4.0], 2e-3, start=2.0), [0, 0, 4e-3])
    t = np.round(np.arange(0, 20.0 + 1e-9, 0.01), 2)
    src = tmp_path / "alpha.csv"
    src.write_text("t,alpha\n" + "".join(f"{x:.2f},0.0\n" for x in t))
    out = tmp_path / "o.csv"
    rate = 1e-5  # rad/s: 0.2 mrad after 20 s, where the budget's map is linear to 1 %
    argv = ["simulate", "--alpha", str(src), "-o", str(out), "--seed", "0"]
    assert main([*argv, "--eskin-drift", repr(rate)]) == 0
    text = [ln for ln in out.read_text().splitlines() if not ln.startswith("#")]
    F = read_columns(out, text[0].split(","))["F_l"]
    assert "eskin_drift_rad_s = 1e-05" in out.read_text()
    capsys.readouterr()
    assert main(["analyse", "--json", "--eskin-drift", repr(rate)]) == 0
    sb = json.loads(capsys.readouterr().out)["sensor_budget"]
    late = t >= 10.0
    slope = np.polyfit(t[late], F[late], 1)[0]
    # the static map bends (1 mrad of bias costs 13.9 mN, its slope at 0 is 14.6 mN/mrad):
    # over 0.2 mrad the slope changes by about 1 %
    assert slope == pytest.approx(sb["lift_error_per_mrad_N"] * 1e3 * rate, rel=0.02)
    assert sb["drift_time_to_limit_s"] == pytest.approx(sb["bias_range_rad"][1] / rate)
    assert main(["simulate", "--alpha", str(src), "-o", str(out), "--eskin-drift", "1"]) == 2
    assert "--eskin-drift" in capsys.readouterr().err
