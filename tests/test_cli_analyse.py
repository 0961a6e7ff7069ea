"""``wingctl analyse``: the JSON keys, the text report, the envelope, and bad input."""

import dataclasses
import json
import math
import subprocess
import sys

import pytest

from wingctl.analysis import analyse
from wingctl.cli import main

KEYS = (
    "crossover_rad_s",
    "phase_margin_deg",
    "gain_margin_db",
    "gain_margin_freq_rad_s",
    "bandwidth_P_cmd_theta_rad_s",
    "bandwidth_theta_ref_theta_rad_s",
    "closed_loop_poles",
    "observer_poles",
)


def test_analyse_json_has_the_issues_keys_and_numbers(capsys):
    assert main(["analyse", "--lift-ref", "0.2", "--alpha", "0.05", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(KEYS) <= set(out)
    res = analyse(0.2, 0.05)
    assert out["phase_margin_deg"] == pytest.approx(res.margins_P.phase_margin_deg)
    assert out["gain_margin_db"] == pytest.approx(res.margins_P.gain_margin_db)
    assert out["bandwidth_P_cmd_theta_rad_s"] == pytest.approx(res.bandwidth_P_cmd_theta)
    assert len(out["closed_loop_poles"]) == 13 and len(out["observer_poles"]) == 3
    assert all(len(p) == 2 for p in out["closed_loop_poles"])
    assert max(re for re, _ in out["closed_loop_poles"]) < 0


def test_infinite_margins_serialise_as_null():
    res = analyse(0.2, 0.0)
    m = dataclasses.replace(
        res.margins_P, gain_margin=math.inf, gain_margin_db=math.inf, gain_margin_freq=math.nan
    )
    s = dataclasses.replace(res, margins_P=m).summary()
    text = json.dumps(s, allow_nan=False)  # strict JSON: would raise on inf or nan
    back = json.loads(text)
    assert back["gain_margin_db"] is None and back["gain_margin_freq_rad_s"] is None


def test_analyse_text_report(capsys):
    assert main(["analyse"]) == 0
    out = capsys.readouterr().out
    assert "phase margin 51.6 deg at 3.149 rad/s" in out
    assert "alpha known   -609.6, -1.991±3.476j, -1" in out


def test_analyse_envelope_for_one_lift_reference(capsys):
    assert main(["analyse", "--envelope", "--lift-ref", "0.2"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 22 and lines[0].split()[:3] == ["F_ref", "alpha", "PM"]
    assert main(["analyse", "--envelope", "--lift-ref", "0.2", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 20 and all(r["phase_margin_deg"] >= 45 for r in rows)


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["analyse", "--lift-ref", "0.9"], "achievable lift range is [0.0570, 0.3263] N"),
        (["analyse", "--alpha", "-0.10965133"], "at a pressure limit"),
        (["analyse", "--alpha", "x"], "--alpha must be a number"),
    ],
)
def test_unreachable_operating_point_exits_2_with_one_line(argv, fragment):
    proc = subprocess.run(
        [sys.executable, "-m", "wingctl.cli", *argv], capture_output=True, text=True
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr


def test_analyse_json_has_the_robustness_keys_at_every_break(capsys):
    """Issue 12's keys: per break disk margins, gain range and delay margin, the stability
    verdict and the sensor budget; the e-skin numbers are the paper design's fragility (L4):
    a delay margin of about 14 ms and a lower gain limit near 0.95 (the static divergence
    1/(1 + a_alpha F_theta/F_alpha), which the budget computes independently)."""
    assert main(["analyse", "--lift-ref", "0.2", "--alpha", "0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    breaks = {"P_cmd", "theta_meas", "P_meas"}
    assert (
        set(out["disk_margins"]) == set(out["gain_range"]) == set(out["delay_margin_s"]) == breaks
    )
    assert out["stable"] is True
    for at in breaks:
        d = out["disk_margins"][at]
        assert 0 < d["alpha"] < 2 and 0 < d["phase_deg"] < 90
        lo, hi = d["gain_range"]
        # the disk's gain interval lies inside the classic one (a disk is a subset of the
        # gain-only perturbations), and both contain the nominal gain 1
        g_lo, g_hi = out["gain_range"][at]
        assert g_lo <= lo < 1 < hi <= (math.inf if g_hi is None else g_hi)
        assert out["delay_margin_s"][at] > 0
    sb = out["sensor_budget"]
    assert out["gain_range"]["theta_meas"][0] == pytest.approx(sb["dc_gain_limit"], rel=1e-6)
    assert 0.94 < out["gain_range"]["theta_meas"][0] < 0.96
    assert 0.012 < out["delay_margin_s"]["theta_meas"] < 0.016
    assert sb["scale_range"][0] < 1 < sb["scale_range"][1]
    assert sb["bias_range_rad"][0] < 0 < sb["bias_range_rad"][1]
    assert sb["lift_error_per_mrad_N"] < 0 and sb["lift_error_per_percent_scale_N"] < 0
    json.dumps(out, allow_nan=False)


def test_analyse_text_reports_the_robustness_of_each_break(capsys):
    assert main(["analyse"]) == 0
    out = capsys.readouterr().out
    assert "robustness at each break (closed loop stable):" in out
    assert "e-skin measurement   gain range [0.9505, 2.168], delay margin 0.01386 s" in out
    assert "mN per mrad of bias" in out
