"""Ctrl-C stops any command within 2 s, with exit status 130 and no partial output.

Issue 14: Ctrl-C did not stop a Monte Carlo batch (it finished every queued
run, up to a minute later), and during a long simulation Python sees the
signal only when the compiled integrator returns.  Each test runs the real
``wingctl`` in its own session, as a terminal would, waits until the
command's computation has started (a marker file written on entry to it),
sends SIGINT to the foreground process group (what Ctrl-C does) and checks:
exit status 130, exactly ``wingctl: interrupted`` on stderr, no output file,
no temporary file, no process of the session left.

The issue's requirement is 2 s; the design answers within ``isolate.GRACE``
(0.5 s) plus process teardown, as measured and recorded in the README.  The
tests do not time the machine: they check that the command is still running
when the signal is sent and that it stops long before its computation could
have finished (the runs interrupted take tens of seconds more on their own),
with a bound of 10 s that only a command waiting for its work would miss.
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from wingctl.cli import main
from wingctl.cli.isolate import GRACE, run_isolated

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs POSIX fork/killpg")

#: Runs ``wingctl ARGV`` as the program would (``main()`` without argv), after wrapping
#: MODULE:FUNC so that entering the computation creates MARKER.
LAUNCH = """
import importlib, pathlib, sys
marker, target, *argv = sys.argv[1:]
module, name = target.split(":")
mod = importlib.import_module(module)
real = getattr(mod, name)
def entered(*args, **kwargs):
    pathlib.Path(marker).touch()
    return real(*args, **kwargs)
setattr(mod, name, entered)
sys.argv = ["wingctl", *argv]
from wingctl.cli import main
sys.exit(main())
"""


def _session_processes(sid: int) -> list[str]:
    """Live (non-zombie) processes of session ``sid``."""
    found = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2 :].split()
        state, session = fields[0], int(fields[3])
        if session == sid and state != "Z":
            found.append(f"{d.name} {state}")
    return found


def _interrupt(tmp_path, target, argv, after, group=True, timeout=240):
    """Start, wait for the computation plus ``after`` s, SIGINT; the result.

    ``group``: to the foreground process group, as Ctrl-C does; else to the
    process only, as ``kill -INT PID`` does.
    """
    marker = tmp_path / "entered"
    proc = subprocess.Popen(
        [sys.executable, "-c", LAUNCH, str(marker), target, *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    deadline = time.monotonic() + timeout
    while not marker.exists():
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            out, err = proc.communicate()
            pytest.fail(f"the computation never started: {proc.returncode} {err}")
        time.sleep(0.02)
    time.sleep(after)
    assert proc.poll() is None, "finished before the signal: make the run longer"
    sent = time.monotonic()
    (os.killpg if group else os.kill)(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    latency = time.monotonic() - sent
    time.sleep(0.2)  # killed processes need a moment to be reaped
    return proc, out, err, latency, _session_processes(proc.pid)


def _check(proc, out, err, latency, left, folder, inputs):
    assert proc.returncode == 130, err
    assert err == "wingctl: interrupted\n", err
    assert out == ""
    assert latency < 10.0, f"took {latency:.2f} s: the command waited for its computation"
    assert left == [], left  # the child and every worker are gone
    assert sorted(p.name for p in folder.iterdir()) == sorted(["entered", *inputs])


@pytest.fixture(scope="module")
def long_input(tmp_path_factory):
    """Two hours of alpha(t) at 100 Hz: about 6 s in the compiled integrator here."""
    path = tmp_path_factory.mktemp("long") / "long.csv"
    t = np.arange(720_001) / 100.0
    a = np.radians(4.0) * np.sin(2 * np.pi * t / 12.0)
    np.savetxt(path, np.column_stack([t, a]), delimiter=",", header="t,alpha", comments="")
    return path


def test_ctrl_c_stops_a_long_simulation_inside_the_integrator(tmp_path, long_input):
    out = tmp_path / "o.csv"
    argv = ["simulate", "--alpha", str(long_input), "-o", str(out)]
    # 1 s after simulate() is entered: trim, compile and checks are done, the numba
    # integrator (which never looks at signals) has seconds to go
    res = _interrupt(tmp_path, "wingctl.sim:simulate", argv, after=1.0)
    _check(*res, tmp_path, [])


def test_an_interrupted_forced_run_leaves_the_previous_output(tmp_path, long_input):
    out = tmp_path / "o.csv"
    out.write_text("previous result\n")
    argv = ["simulate", "--alpha", str(long_input), "-o", str(out), "--force"]
    res = _interrupt(tmp_path, "wingctl.sim:simulate", argv, after=1.0)
    _check(*res, tmp_path, ["o.csv"])
    assert out.read_text() == "previous result\n"


@pytest.mark.parametrize("group", [True, False], ids=["ctrl-c", "kill -INT"])
def test_ctrl_c_stops_a_monte_carlo_batch_and_its_workers(tmp_path, group):
    # 4 s after montecarlo() is entered the batch runs in its process pool; without
    # the child process the pool finished every queued run first.  20,000 runs take
    # about 40 s on 2 cores here (10,000 about 20 s, the target), so the signal
    # always lands mid-batch; 2,000 runs had become fast enough (about 4 s) to finish
    # just before it, and the interrupt then hit the interpreter's exit instead
    out = tmp_path / "mc.csv"
    argv = ["montecarlo", "--n", "20000", "--workers", "2", "--no-progress", "-o", str(out)]
    res = _interrupt(tmp_path, "wingctl.studies.montecarlo:montecarlo", argv, 4.0, group)
    _check(*res, tmp_path, [])


def test_ctrl_c_stops_a_tune_and_its_workers(tmp_path):
    # 4 s after tune() is entered the Sobol screen runs in its process pool
    out = tmp_path / "t.toml"
    argv = ["tune", "--workers", "2", "--budget", "400", "-o", str(out)]
    res = _interrupt(tmp_path, "wingctl.design:tune", argv, 4.0)
    _check(*res, tmp_path, [])


def test_ctrl_c_stops_the_report(tmp_path):
    out = tmp_path / "r.pdf"
    argv = ["report", "-o", str(out), "--png", str(tmp_path / "p1.png")]
    res = _interrupt(tmp_path, "wingctl.report:build_report", argv, after=1.0)
    _check(*res, tmp_path, [])


# -- the supervisor itself ---------------------------------------------------------------
def test_the_childs_status_is_passed_on(capfd):
    assert run_isolated(lambda: 7) == 7
    assert run_isolated(lambda: 0) == 0


def test_a_child_killed_by_a_signal_is_one_line(capfd, tmp_path):
    leftover = tmp_path / "o.csv"

    def killed():
        from wingctl.files import temporary_path

        temporary_path(leftover).write_text("half")  # a write cut short
        os.kill(os.getpid(), signal.SIGKILL)
        return 0

    assert run_isolated(killed, lambda pid: [leftover]) == 128 + signal.SIGKILL
    err = capfd.readouterr().err.strip().splitlines()
    assert err == ["wingctl: error: the command's process was killed by SIGKILL"]
    assert list(tmp_path.iterdir()) == []  # its temporary file is removed
    assert GRACE < 1.0


#: Ctrl-C while the command modules load: a finder raises KeyboardInterrupt when the
#: CLI's main module is imported, as SIGINT would at that instant (deterministic, no timing).
EARLY = """
import sys
class Interrupt:
    def find_spec(self, name, path=None, target=None):
        if name == "wingctl.cli._main":
            raise KeyboardInterrupt
sys.meta_path.insert(0, Interrupt())
sys.argv = ["wingctl", "analyse"]
from wingctl.cli import main
sys.exit(main())
"""


def test_ctrl_c_while_the_commands_load_exits_130_without_a_traceback():
    r = subprocess.run([sys.executable, "-c", EARLY], capture_output=True, text=True, timeout=60)
    assert r.returncode == 130
    assert r.stderr == "wingctl: interrupted\n" and r.stdout == ""


def test_ctrl_c_while_the_parser_is_built_exits_130(monkeypatch, capsys):
    import wingctl.cli._main as cli_main

    def interrupted():
        raise KeyboardInterrupt

    monkeypatch.setattr(cli_main, "build_parser", interrupted)
    assert main(["analyse"]) == 130
    assert capsys.readouterr().err == "wingctl: interrupted\n"
