"""RODAS4's run function (wingctl.sim.run_call): the chunks of a run and concurrent calls
leave its numbers unchanged, bit for bit."""

from __future__ import annotations

import threading
import warnings

import numpy as np
import pytest

import wingctl
from wingctl.disturbances import gusts
from wingctl.sim import Simulator, run_call
from wingctl.sim.samples import masks_of
from wingctl.system import loop_model, trim_state


@pytest.fixture(scope="module")
def gust_run():
    p = wingctl.WingParams()
    t = gusts.PAPER_GUSTS.time(0.01)
    loop = wingctl.closed_loop(p)
    lm = loop_model(loop)
    inputs = {"F_ref": p.F_ref, "alpha": gusts.PAPER_GUSTS.alpha(t)}
    U = np.array([np.broadcast_to(inputs.get(k, 0.0), t.shape) for k in loop.input_labels])
    U, M = masks_of(lm, loop.input_labels, U)
    x0 = trim_state(loop, U[:, 0])
    return Simulator(lm), t, U, M, x0


def test_the_run_is_the_same_whatever_its_chunks(gust_run, monkeypatch):
    """Every group starts afresh, so cutting the 2020 intervals into calls of 16 (127
    calls) instead of 2048 (one call) gives the same bits."""
    sim, t, U, M, x0 = gust_run
    whole = sim.integrate(t, U, M, x0)
    monkeypatch.setattr(run_call, "CHUNK", 16)
    cut = sim.integrate(t, U, M, x0)
    assert whole.stats["calls"] == 1 and cut.stats["calls"] == 127
    for a, b in ((whole.states, cut.states), (whole.outputs, cut.outputs)):
        assert np.array_equal(a, b)


def test_concurrent_runs_of_one_simulator_are_independent(gust_run):
    """The C keeps no state and the arrays are the call's own, and ctypes releases the GIL:
    four threads running the same simulator at once each get the sequential run's bits."""
    sim, t, U, M, x0 = gust_run
    ref = sim.integrate(t, U, M, x0)
    got: list = [None] * 4

    def work(i):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            got[i] = sim.integrate(t, U, M, x0)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    for run in got:
        assert np.array_equal(run.states, ref.states)
        assert np.array_equal(run.outputs, ref.outputs)
