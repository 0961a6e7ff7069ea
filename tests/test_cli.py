import json
import subprocess
import sys

import pytest

from wingctl import trim
from wingctl.cli import main


def test_trim_json(capsys, params):
    assert main(["trim", "--lift-ref", "0.2", "--alpha", "0.05", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    tp = trim(0.2, 0.05, params)
    assert out["theta"] == pytest.approx(tp.theta) and out["P"] == pytest.approx(tp.P)


def test_trim_text(capsys):
    assert main(["trim", "--lift-ref", "0.2"]) == 0
    assert "P     = 53600.6 Pa" in capsys.readouterr().out


def test_trim_with_config(tmp_path, capsys, params):
    cfg = tmp_path / "w.toml"
    params.replace(E_w=150e3).to_toml(cfg)
    assert main(["trim", "--lift-ref", "0.2", "--config", str(cfg), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["P"] > trim(0.2, 0.0, params).P


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (
            ["trim", "--lift-ref", "0.9", "--alpha", "0.1"],
            "achievable lift range is [0.1791, 0.4416] N",
        ),
        (["trim", "--lift-ref", "abc"], "--lift-ref must be a number"),
        (["trim", "--lift-ref", "inf"], "--lift-ref must be finite"),
        (["trim"], "required: --lift-ref"),
        (["trim", "--lift-ref", "0.2", "--config", "/no/such.toml"], "not found"),
        (["nonsense"], "invalid choice"),
    ],
)
def test_bad_input_exits_2_with_one_line(argv, fragment):
    proc = subprocess.run(
        [sys.executable, "-m", "wingctl.cli", *argv], capture_output=True, text=True
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr


def test_closed_pipe_is_not_an_error():
    # `wingctl ... | head`: the reader is gone before wingctl writes. Close our end of
    # the pipe at once, so the child's write fails with EPIPE every time.
    proc = subprocess.Popen(
        [sys.executable, "-m", "wingctl.cli", "config", "--show"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    proc.stdout.close()
    err = proc.stderr.read()
    proc.wait(timeout=60)
    assert proc.returncode == 141, err
    assert err == "", err
