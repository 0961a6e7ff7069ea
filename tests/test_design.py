"""The tuner (wingctl.design, ``wingctl tune``): space, Pareto set, evaluation, search, CLI."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wingctl import WingParams
from wingctl.analysis import Analyser
from wingctl.analysis.point import loop_transfer
from wingctl.analysis.robust import break_margins
from wingctl.cli import main
from wingctl.design import DesignSpace, Evaluator, Setting, evaluator, pareto_mask, tune
from wingctl.design.constraints import eskin_gain, margin_constraints, sampled_constraints
from wingctl.design.summary import tuned_toml
from wingctl.errors import ParameterError
from wingctl.params.spec import DesignSpec

#: A spec the designs near the paper's meet, analysed at g = 1 only (fast): the paper's
#: disk margin is 0.026 at the envelope's ends, its delay margin 14 ms.
EASY = DesignSpec(
    disk_margin_min=0.01,
    delay_margin_min_s=0.001,
    latency_s=0.0,
    sample_rate_hz=100.0,
    eskin_scale_min=1.0,
    eskin_scale_max=1.0,
)
#: Knobs within +-20 % of the paper's, the leak fixed (the paper's random walk).
NEAR_PAPER = DesignSpace(
    leak=False,
    bounds=(
        ("kp", 4e5, 6e5),
        ("ki", 4e5, 6e5),
        ("Q_theta", 8e-3, 1.2e-2),
        ("Q_theta_dot", 8e-3, 1.2e-2),
        ("Q_alpha", 0.8, 1.2),
    ),
)


# -- the Pareto set ------------------------------------------------------------------
def _dominates(a, b):
    return a[0] <= b[0] and a[1] >= b[1] and (a[0] < b[0] or a[1] > b[1])


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(st.sampled_from([0.5, 0.6, 0.7, 0.8]), st.sampled_from([0.0, 0.1, 0.2, 0.3])),
        min_size=1,
        max_size=25,
    )
)
def test_front_is_exactly_the_non_dominated_set(points):
    # small value sets force ties: equal points are all kept, dominated ones never
    r, d = np.array(points).T
    mask = pareto_mask(r, d)
    pts = list(zip(r, d, strict=True))
    for i, p in enumerate(pts):
        dominated = any(_dominates(q, p) for q in pts)
        assert mask[i] == (not dominated), (p, pts)


def test_front_ignores_nan_and_rejects_mismatched_lengths():
    mask = pareto_mask([0.5, math.nan, 0.9], [0.1, 0.9, 0.2])
    assert mask.tolist() == [True, False, True]
    with pytest.raises(ValueError, match="same length"):
        pareto_mask([0.5], [0.1, 0.2])


# -- the space -----------------------------------------------------------------------
@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(0.0, 1.0), min_size=6, max_size=6))
def test_space_maps_the_cube_to_log_scaled_bounds_and_back(u):
    space = DesignSpace()
    values = space.to_values(u)
    np.testing.assert_allclose(space.to_unit(values), u, atol=1e-12)
    for name, lo, hi in space.bounds:
        assert lo * (1 - 1e-12) <= values[name] <= hi * (1 + 1e-12)
    p = space.apply(WingParams(), values)
    assert space.values_of(p) == pytest.approx(values, rel=1e-15)


def test_space_without_leak_keeps_the_configuration_s_t_alpha():
    space = DesignSpace(leak=False)
    assert "T_alpha" not in space.names and space.dim == 5
    assert space.apply(WingParams(T_alpha=3.0), space.to_values([0.5] * 5)).T_alpha == 3.0
    with pytest.raises(ParameterError, match="0 < lo < hi"):
        DesignSpace(bounds=(("kp", 2.0, 1.0),))
    with pytest.raises(ParameterError, match="unknown"):
        DesignSpace(bounds=(("kd", 1.0, 2.0),))


# -- the evaluation ------------------------------------------------------------------
def test_eskin_gain_scales_the_loop_at_the_eskin():
    # a gain g on the reading multiplies L_theta by g: its stable gain range divides by g
    res = Analyser().analyse(0.2, 0.0)
    ref = break_margins(loop_transfer(res.torn, "theta_meas"), "t")
    for g in (0.97, 1.5):
        m = break_margins(loop_transfer(eskin_gain(res.torn, g), "theta_meas"), "t")
        np.testing.assert_allclose(m.gain_range, np.array(ref.gain_range) / g, rtol=1e-6)


@pytest.fixture(scope="module")
def easy():
    return evaluator(Setting(spec=EASY, space=NEAR_PAPER))


def test_the_paper_s_design_reproduces_its_eskin_numbers(easy):
    # paper-notes L4: gain range [0.9506, 2.168] and a delay margin of about 14 ms at the
    # e-skin; the RMSE ratio 0.665 of gust_study (paper-notes N16)
    e = easy.evaluate_params(WingParams())
    lo, _ = e.details["gain range low@theta_meas a=+0.000"]
    hi, _ = e.details["gain range high@theta_meas a=+0.000"]
    assert lo == pytest.approx(0.9506, abs=2e-4) and hi == pytest.approx(2.168, abs=2e-3)
    tau, _ = e.details["delay@theta_meas a=+0.000 g=1"]
    assert tau == pytest.approx(0.0139, abs=5e-4)
    assert e.rmse_ratio == pytest.approx(0.6654, abs=1e-3)
    assert e.feasible and e.steady_lift_error_N < 1e-9  # no leak: no steady bias


def test_the_paper_s_design_fails_the_default_spec_at_the_low_eskin_scale():
    slacks, _, disk, _ = margin_constraints(WingParams(), DesignSpec())
    assert slacks["stable a=+0.000 g=0.9"] < 0  # 0.9 < 0.9506: unstable
    assert slacks["gain range low@theta_meas a=+0.000"] < 0
    assert disk == 0.0


def test_a_small_tune_writes_a_config_that_meets_its_spec(easy, tmp_path):
    r = tune(easy.setting, budget=8, seed=1, workers=1)
    assert r.chosen is not None and r.chosen.feasible
    assert any(k.startswith("sampled disk@") for k in r.chosen.slacks)  # verified sampled
    assert r.chosen.rmse_ratio == min(e.rmse_ratio for e in r.evaluations if e.feasible)
    path = tmp_path / "tuned.toml"
    path.write_text(tuned_toml(r))
    loaded, spec = WingParams.from_toml(path), DesignSpec.from_toml(path)
    assert spec == EASY
    # re-evaluated independently: a new evaluator on the loaded file alone
    again = Evaluator(Setting(params=loaded, spec=spec, space=NEAR_PAPER))
    e = again.evaluate_params(loaded)
    assert e.feasible and e.margin >= 0.0
    sampled, _ = sampled_constraints(loaded, spec)
    assert min(sampled.values()) >= 0.0
    assert e.rmse_ratio == pytest.approx(r.chosen.rmse_ratio, rel=1e-9)
    assert r.front.any() and all(r.evaluations[i].relaxed_feasible for i in np.where(r.front)[0])


def test_an_impossible_spec_is_a_clear_result_not_an_error(easy):
    # a disk margin of 2 (the largest valid) is beyond any loop: nothing is feasible,
    # the closest design says the disk margin binds, and the front is still there
    setting = Setting(spec=EASY.replace(disk_margin_min=2.0), space=NEAR_PAPER)
    r = tune(setting, budget=8, seed=0, workers=1)
    assert r.chosen is None and not r.feasible.any()
    assert r.closest.binding.startswith("disk@")
    assert "misses it by" in r.closest.describe_binding()
    assert r.front.any()


# -- the command line ----------------------------------------------------------------
@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["--budget", "3"], "--budget"),
        (["--budget", "x"], "--budget"),
        (["--seed", "-1"], "--seed"),
        (["--workers", "0"], "--workers"),
        (["--figure", "{tmp}/f.pdf"], "must end in .png or .svg"),
        (["--alpha", "{tmp}/missing.csv"], "no such file"),
        (["--spec", "{tmp}/bad.toml"], "malformed TOML"),
        (["--spec", "{tmp}/range.toml"], "disk_margin_min"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, argv, fragment):
    (tmp_path / "bad.toml").write_text("[spec\n")
    (tmp_path / "range.toml").write_text("[spec]\ndisk_margin_min = -1.0\n")
    argv = [a.format(tmp=tmp_path) for a in argv]
    status = main(["tune", "-o", str(tmp_path / "t.toml"), *argv])
    err = capsys.readouterr().err
    assert status == 2 and len(err.strip().splitlines()) == 1 and fragment in err, err
    assert not (tmp_path / "t.toml").exists()


def test_the_shipped_tuned_example_meets_the_spec_it_claims(capsys):
    # examples/tuned_100hz.toml: written by the default `wingctl tune`; its [spec] is the
    # default one (100 Hz, 20 ms, e-skin scale [0.9, 1.1], disk margin 0.3)
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "examples" / "tuned_100hz.toml"
    params, spec = WingParams.from_toml(path), DesignSpec.from_toml(path)
    assert spec == DesignSpec() and math.isfinite(params.T_alpha)
    slacks, _, disk, _ = margin_constraints(params, spec)
    assert min(slacks.values()) >= 0.0, min(slacks, key=slacks.get)
    assert disk >= spec.disk_margin_min
    sampled, _ = sampled_constraints(params, spec)  # at 100 Hz with 20 ms of latency
    assert min(sampled.values()) >= 0.0, min(sampled, key=sampled.get)
    # every command takes it: the linear analysis, for one
    assert main(["analyse", "--config", str(path), "--json"]) == 0
    poles = json.loads(capsys.readouterr().out)["closed_loop_poles"]
    assert max(re for re, _ in poles) < 0.0


def test_a_designs_start_is_its_own_stabilising_steady_state(params):
    """The objective runs each design from trim_state(nominal loop, params=design): Newton
    from the nominal rest state toward the design's Q, R and gains. It must land on the
    design's own steady state (whose covariance is the stabilising Riccati solution), not
    on an indefinite root as Monte Carlo plants could (docs/paper-notes.md N22)."""
    import wingctl
    from wingctl.design.evaluate import loop_parameters
    from wingctl.system import loop_model, trim_state

    loop = wingctl.closed_loop(params)
    lm = loop_model(loop)
    u = np.array([params.F_ref, 0.0, 0.0])
    rng = np.random.default_rng(0)
    for _ in range(8):  # Q over six decades, R over four, the gains over one
        design = params.replace(
            Q_diag=tuple(np.array(params.Q_diag) * 10 ** rng.uniform(-3, 3, 3)),
            R=params.R * 10 ** rng.uniform(-2, 2),
            kp=params.kp * 10 ** rng.uniform(-0.5, 0.5),
            ki=params.ki * 10 ** rng.uniform(-0.5, 0.5),
        )
        x = trim_state(loop, u, params=loop_parameters(lm, design), model=lm)
        own = trim_state(wingctl.closed_loop(design), u)
        # both are Newton's fixed points to 1e-10 of max(scale, |x|) (newton's stopping
        # rule); the indefinite root differs by O(1) of that
        assert np.max(np.abs(x - own) / np.maximum(lm.scales, np.abs(own))) < 1e-8
