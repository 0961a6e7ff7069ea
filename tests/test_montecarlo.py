"""Batch Monte Carlo: runs equal single runs, every backend gives the same DataFrame."""

import json

import numpy as np
import pandas as pd
import pytest

import wingctl
from wingctl.cli import main
from wingctl.disturbances import gusts
from wingctl.errors import OperatingPointError
from wingctl.observers.covariance import covariance_from_states
from wingctl.studies import scenarios
from wingctl.studies.montecarlo import METRICS, Uncertainty, montecarlo, sample, single_run
from wingctl.studies.montecarlo import runs as mc_runs
from wingctl.studies.montecarlo.runs import _plant, uncertain_loop
from wingctl.system import loop_model, newton, steady_state_sensitivity, trim_state


@pytest.fixture(scope="module")
def batch():
    # seed 0: runs 0 and 11 are plants the nominal controller cannot hold at rest
    return montecarlo(12, seed=0, workers=1, progress=False)


def test_columns_and_reproducible_samples(batch, params):
    assert list(batch.columns) == [
        "amplitude",
        "duration",
        *Uncertainty().spread,
        *METRICS,
        "error",
    ]
    assert batch.index.name == "run" and len(batch) == 12
    again = sample(12, Uncertainty(), params, seed=0)
    pd.testing.assert_frame_equal(batch[again.columns], again)
    lo, hi = Uncertainty().amplitude
    assert batch["amplitude"].between(lo, hi).all()
    # run i does not depend on how many runs are drawn
    pd.testing.assert_frame_equal(sample(5, Uncertainty(), params, seed=0), again.iloc[:5])
    # log-normal factors: the stiffness spread is 5 % (a loose check on 200 draws)
    big = sample(200, Uncertainty(), params, seed=1)
    assert np.std(np.log(big["E_w"] / params.E_w)) == pytest.approx(0.05, rel=0.2)


@pytest.mark.parametrize("run", [1, 4, 9])
def test_batch_rows_equal_single_runs(batch, run, params):
    row = batch.iloc[run]
    metrics = single_run(row[: 2 + len(Uncertainty().spread)].to_dict(), params)
    for k in METRICS:
        assert metrics[k] == row[k], k  # same numbers through the same code: exact
    assert row["error"] == ""


def test_unstable_resting_states_are_flagged(batch, params):
    # seed 0: runs 0 and 11 are plants the nominal controller cannot hold at rest
    assert list(batch.index[~batch["stable"].astype(bool)]) == [0, 11]
    n = 2 + len(Uncertainty().spread)
    t = np.linspace(0.0, 40.0, 2001)
    for run, grows in ((0, True), (1, False)):
        sys = uncertain_loop(_plant(batch.iloc[run][:n].to_dict(), params), params)
        u0 = {"F_ref": params.F_ref, "alpha": 0.0, "theta_noise": 0.0}
        x0 = trim_state(sys, u0) * (1.0 + 1e-6)  # a nudge off the resting state
        r = wingctl.simulate(sys, t, u0, x0)
        P = r.outputs[sys.output_labels.index("P")]
        # unstable: a limit cycle between the pressure limits; stable: back to rest
        assert (np.ptp(P[-500:]) > 1e3) == grows  # Pa


def _sigma_min(lm, x):
    """Smallest eigenvalue of the observer's covariance in a loop state."""
    idx = [i for i, k in enumerate(lm.system.state_labels) if k.startswith("observer_Sigma")]
    return float(np.linalg.eigvalsh(covariance_from_states(x[idx]))[0])


def test_the_resting_state_is_the_stabilising_one(params):
    """Seed 0, run 14: Newton from the nominal steady state lands on the root where the
    EKF's covariance is indefinite (the Riccati equation's other solution, an unstable
    equilibrium no filter reaches), and the run blew up; the study finds the stable one
    (docs/paper-notes.md N22)."""
    n = 2 + len(Uncertainty().spread)
    row = sample(15, Uncertainty(), params, seed=0).iloc[14][:n].to_dict()
    b = mc_runs._batch(params)
    p = b.param_vector(_plant(row, params))
    u0 = [params.F_ref, 0.0, 0.0]
    wrong = newton(b.lm, b.guess, np.asarray(u0), p)
    assert _sigma_min(b.lm, wrong) < 0.0 and not b.stable(wrong, u0, p)
    x, stable = b.steady_state(u0, p)
    assert stable and _sigma_min(b.lm, x) > 0.0
    m = single_run(row, params)
    assert m["stable"] and m["alpha_hat_rmse"] < 0.5  # rad; the blown-up run gave NaN


def test_steady_state_sensitivity_is_the_derivative_of_the_steady_state(params):
    """dx*/dp from the implicit function theorem against central differences of Newton's
    steady states, for the three parameters that move it most (step 1e-5 relative: the
    steady state is curved enough in one of them that 1e-3 left a truncation error of
    0.5 %, and 1e-5 leaves 5e-7; Newton's tolerance 1e-10 on the scaled states adds at
    most 1e-10 / 2e-5 = 5e-6 of a scaled state per relative unit of the parameter)."""
    b = mc_runs._batch(params)
    lm, u = b.lm, np.array([params.F_ref, 0.0, 0.0])
    S = steady_state_sensitivity(lm, b.guess, u) / lm.scales[:, None]  # scaled states
    pull = np.linalg.norm(S, axis=0) * np.abs(lm.p0)
    for k in np.argsort(pull)[-3:]:
        h = 1e-5 * abs(lm.p0[k])
        up, dn = lm.p0.copy(), lm.p0.copy()
        up[k] += h
        dn[k] -= h
        fd = (newton(lm, b.guess, u, up) - newton(lm, b.guess, u, dn)) / (2 * h) / lm.scales
        np.testing.assert_allclose(S[:, k], fd, rtol=1e-4, atol=1e-4 * np.abs(S[:, k]).max())


def test_runs_that_fail_are_reported(monkeypatch, params):
    def no_rest(*args, **kwargs):
        raise OperatingPointError("no steady state found (test)")

    monkeypatch.setattr(mc_runs._Batch, "steady_state", no_rest)
    df = montecarlo(2, seed=0, workers=1, progress=False)
    assert (df["error"] == "no steady state found (test)").all()
    assert df[[m for m in METRICS if m != "stable"]].isna().all().all()
    assert not df["stable"].astype(bool).any()
    with pytest.raises(OperatingPointError):
        single_run(sample(1, Uncertainty(), params).iloc[0].to_dict(), params)


def test_no_uncertainty_reproduces_the_gust_study(params):
    spec = Uncertainty(amplitude=(0.15, 0.15), duration=(2.0, 2.0), spread={})
    df = montecarlo(1, uncertainty=spec, workers=1, progress=False)
    fam = gusts.PAPER_GUSTS.replace(amplitude=0.15, duration=2.0)
    run = scenarios.gust_study(params, fam, dt=0.02)
    # the Monte Carlo's Newton steady state equals the closed-form trim to ~1e-10; the runs
    # differ by their tolerances (rtol 1e-5 against the study's 1e-6): the Monte Carlo's
    # metrics are within 2e-5 relative of converged ones (measured, runs._RTOL)
    assert df["lift_rmse"].iloc[0] == pytest.approx(run.metrics["rmse_controlled"], rel=2e-5)
    assert df["saturation_time"].iloc[0] == pytest.approx(run.metrics["saturation_time"])
    assert bool(df["stable"].iloc[0])


def test_local_pool_gives_the_same_dataframe(batch):
    par = montecarlo(12, seed=0, workers=2, chunk_size=3, progress=False)
    pd.testing.assert_frame_equal(par, batch)


def test_dask_backend_gives_the_same_dataframe(batch):
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        df = montecarlo(12, seed=0, backend="dask", client=client, chunk_size=5, progress=False)
    pd.testing.assert_frame_equal(df, batch)


def test_bad_arguments():
    with pytest.raises(ValueError, match="n = 0"):
        montecarlo(0, progress=False)
    with pytest.raises(ValueError, match="backend"):
        montecarlo(2, backend="spark", progress=False)
    with pytest.raises(ValueError, match="client"):
        montecarlo(2, backend="dask", progress=False)
    with pytest.raises(ValueError, match="workers"):
        montecarlo(2, workers=0, progress=False)
    with pytest.raises(ValueError, match="unknown wing parameter"):
        Uncertainty(spread={"E_q": 0.1})
    with pytest.raises(ValueError, match="lo <= hi"):
        Uncertainty(duration=(3.0, 1.0))


def test_cli_json(capsys):
    assert main(["montecarlo", "--n", "3", "--workers", "1", "--json", "--no-progress"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["n"] == 3 and len(out["runs"]) == 3
    assert out["summary"]["runs"] == 3
    ok = [r for r in out["runs"] if r["error"] == ""]
    assert all(r["lift_rmse"] is None for r in out["runs"] if r["error"])  # NaN -> null
    assert out["summary"]["failed"] == 3 - len(ok)
    assert out["summary"]["lift_rmse"]["max"] == pytest.approx(max(r["lift_rmse"] for r in ok))


def test_cli_text_and_csv(tmp_path, capsys):
    out_csv = tmp_path / "mc.csv"
    assert main(["montecarlo", "--n", "2", "--workers", "1", "-o", str(out_csv)]) == 0
    text = capsys.readouterr().out
    assert "lift_rmse (N)" in text and "2 runs" in text
    df = pd.read_csv(out_csv, comment="#")
    assert len(df) == 2
    # the provenance block (issue 14): version, configuration hash, seed, a unit per column
    from wingctl.io import read_provenance
    from wingctl.provenance import config_sha256, wingctl_version

    rec = read_provenance(out_csv)
    assert rec["wingctl_version"] == wingctl_version() and rec["seed"] == 0 and rec["n"] == 2
    assert rec["config_sha256"] == config_sha256(wingctl.WingParams())
    assert set(rec["units"]) == set(df.columns)
    assert rec["units"]["E_w"] == "Pa" and rec["units"]["lift_rmse"] == "N"


@pytest.mark.parametrize("argv", [["--n", "0"], ["--n", "x"], ["--workers", "0"], ["--dt", "-1"]])
def test_cli_bad_input(argv, capsys):
    assert main(["montecarlo", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and wingctl.__name__ in err[0]


def test_uncertain_loop_is_wired_like_closed_loop():
    # same blocks, signals and states as wingctl.closed_loop, dropout fallback included
    p = wingctl.WingParams()
    a, b = uncertain_loop(p, p), wingctl.closed_loop(p)
    assert [s.name for s in a.syslist] == [s.name for s in b.syslist]
    assert (a.input_labels, a.output_labels, a.state_labels) == (
        b.input_labels,
        b.output_labels,
        b.state_labels,
    )
    assert [s.input_labels for s in a.syslist] == [s.input_labels for s in b.syslist]
    x = trim_state(b, {"F_ref": 0.2, "alpha": 0.05})
    u = [0.2, 0.05, 1e-3]
    np.testing.assert_allclose(a.dynamics(0.0, x, u), b.dynamics(0.0, x, u), rtol=1e-14)
    # a dropped sample (mask 0) takes the same path in both composed models
    fa, fb = (loop_model(s).function("f") for s in (a, b))
    np.testing.assert_allclose(
        np.asarray(fa(x, u, [0.0], loop_model(a).p0)),
        np.asarray(fb(x, u, [0.0], loop_model(b).p0)),
        rtol=1e-14,
    )


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_real_dask_cluster_gives_the_local_results(tmp_path, batch):
    """`dask scheduler` and `dask worker` as separate processes, as on a real cluster;
    `wingctl montecarlo --scheduler tcp://...` returns the runs the local pool returns."""
    import shutil
    import subprocess
    import sys
    import time
    from pathlib import Path

    dask = shutil.which("dask", path=str(Path(sys.executable).parent))
    if dask is None:
        pytest.skip("the dask command is not installed in this environment")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    log = open(tmp_path / "dask.log", "w")  # closed below
    procs = [
        subprocess.Popen(
            [
                dask,
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                str(port),
                "--dashboard-address",
                ":0",
            ],
            stdout=log,
            stderr=log,
        )
    ]
    try:
        time.sleep(2.0)
        procs.append(
            subprocess.Popen(
                [
                    dask,
                    "worker",
                    address,
                    "--nworkers",
                    "2",
                    "--nthreads",
                    "1",
                    "--dashboard-address",
                    ":0",
                    "--local-directory",
                    str(tmp_path),
                ],
                stdout=log,
                stderr=log,
            )
        )
        out = tmp_path / "mc.csv"
        deadline = time.monotonic() + 120
        while True:
            rc = main(
                [
                    "montecarlo",
                    "--n",
                    "12",
                    "--seed",
                    "0",
                    "--scheduler",
                    address,
                    "--no-progress",
                    "-o",
                    str(out),
                ]
            )
            if rc == 0 or time.monotonic() > deadline:
                break
            time.sleep(1.0)  # the workers are still starting
        assert rc == 0, (tmp_path / "dask.log").read_text()[-2000:]
        df = pd.read_csv(out, index_col="run", keep_default_na=False, comment="#")
        for k in METRICS[1:]:
            np.testing.assert_allclose(df[k].astype(float), batch[k].astype(float), rtol=1e-12)
        assert (df["stable"].astype(str) == batch["stable"].astype(str)).all()
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            p.wait(timeout=30)
        log.close()
