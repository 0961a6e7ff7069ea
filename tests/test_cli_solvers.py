"""`wingctl simulate` runs on the compiled path; --solver scipy gives python-control's answer."""

import numpy as np
import pytest

from wingctl.cli import main
from wingctl.io import read_columns

COLS = ["t", "alpha", "alpha_hat", "theta", "theta_ref", "P", "P_cmd", "F_l"]


@pytest.mark.parametrize("mode", ["controlled", "constant-pressure"])
def test_fast_and_normal_cli_runs_agree_with_noise(tmp_path, mode):
    t = np.round(np.arange(0.0, 3.0 + 1e-9, 0.01), 2)
    a = np.where(t < 1.0, 0.0, np.radians(5.0))
    src = tmp_path / "alpha.csv"
    rows = zip(t.tolist(), a.tolist(), strict=True)
    src.write_text("t,alpha\n" + "".join(f"{x!r},{y!r}\n" for x, y in rows))
    out = {}
    for solver in ("rodas4", "scipy"):
        path = tmp_path / f"out-{solver}.csv"
        argv = ["simulate", "--alpha", str(src), "--mode", mode, "-o", str(path)]
        argv += ["--noise-std", "1e-3", "--seed", "4", "--solver", solver]
        assert main(argv) == 0
        out[solver] = read_columns(path, COLS)
    f, n = out["rodas4"], out["scipy"]
    np.testing.assert_array_equal(f["t"], n["t"])
    # both at rtol 1e-6 on a noisy input: LSODA's error is ~2e-7 N in F_l and ~1e-6 rad in
    # alpha_hat, the compiled path's ~1e-7 (benchmarks/run.py)
    assert np.abs(f["F_l"] - n["F_l"]).max() < 1e-6
    assert np.abs(f["alpha_hat"] - n["alpha_hat"]).max() < 3e-6


def test_the_cli_offers_every_solver_of_the_engine_with_its_default_first():
    """The CLI keeps the list literal (importing the engine would slow --help)."""
    from wingctl.cli.simulate import SOLVER_CHOICES
    from wingctl.sim.engine import DEFAULT_SOLVER, SOLVERS

    assert SOLVER_CHOICES == (*SOLVERS, "scipy")
    assert SOLVER_CHOICES[0] == DEFAULT_SOLVER
