"""Every numeric input has one valid range, checked before any work (issue 14, item 3).

Tables in the style of ``test_robustness_inputs.py``: each case names what
it feeds and the fragment the one-line message must contain.  CLI cases
must exit with status 2, one line on stderr, nothing on stdout; and the
computation they would start is never reached (it is replaced by a function
that fails the test).
"""

import argparse
import dataclasses
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import wingctl
from wingctl import WingParams, errors
from wingctl.cli import main
from wingctl.cli._main import build_parser
from wingctl.cli.options import OPTIONS, SEED_MAX

NUMERIC = ("real", "int", "poly")
FIELDS = [f for f in dataclasses.fields(WingParams) if f.metadata["kind"] in NUMERIC]
#: Fields whose upper bound is a physical limit close to the paper's value (an angle).
ANGLE_LIMITED = {"theta_nat"}
#: Fields whose upper bound is physics, not a sanity bound (a span only removes added mass).
PHYSICALLY_BOUNDED = {"span_factor"}


# -- WingParams: every field has a finite, justified range -----------------------------
@pytest.mark.parametrize("f", FIELDS, ids=lambda f: f.name)
def test_every_field_has_finite_bounds_with_a_reason(f):
    m = f.metadata
    assert math.isfinite(m["lo"]) and math.isfinite(m["hi"]) and m["lo"] < m["hi"]
    assert m["why"], f"{f.name}: the bound needs a reason (param(..., why=...))"
    doc = WingParams.__doc__
    # the field docs state the range ("Valid ..."): for a grouped entry
    # ("F_theta, F_alpha, F_0 : float") the group's text does
    entry = re.search(rf"^    [\w, ]*\b{f.name}\b[\w, ]* : .*?(?=^    \w|\Z)", doc, re.S | re.M)
    assert entry and re.search(r"\bvalid\b", entry.group(0), re.I), f.name


@pytest.mark.parametrize("f", FIELDS, ids=lambda f: f.name)
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_far_outside_physical_sense_is_refused_by_name(f, sign):
    # 1e300 (and -1e300) in every numeric field: refused on construction, naming the
    # field and its range, before any computation could overflow
    m = f.metadata
    value = sign * 1e300
    if m["kind"] == "int":
        value = int(sign) * 10**300
    if m["kind"] == "poly":
        value = tuple([value] * m["length"])
    with pytest.raises(errors.ParameterError) as info:
        WingParams(**{f.name: value})
    msg = str(info.value)
    assert f.name in msg and "outside its valid range" in msg, msg
    assert (
        WingParams.describe()[[r["name"] for r in WingParams.describe()].index(f.name)]["range"]
        in msg
    )


@pytest.mark.parametrize("f", FIELDS, ids=lambda f: f.name)
def test_bounds_are_generous_around_the_papers_wing(f):
    # every paper value sits a factor of 10 inside its bound (angles: inside), so
    # wings far from the paper's pass; the bounds only catch nonsense
    m = f.metadata
    values = getattr(WingParams(), f.name)
    for v in values if isinstance(values, tuple) else (values,):
        if m.get("inf_ok") and v == math.inf:
            continue  # inf means "none" (T_alpha: no leak), accepted beside the range
        scaled = v if f.name in ANGLE_LIMITED | PHYSICALLY_BOUNDED else 10.0 * v
        assert m["lo"] <= scaled <= m["hi"], (f.name, v)


def test_moduli_at_their_bound_fail_cleanly_not_deep_in_scipy():
    # E_w = 1e300 used to pass and fail inside scipy; at the new bound (1e10 Pa) the
    # wing is valid and a lift reference it cannot reach is a clear wingctl error
    stiff = WingParams(E_w=1e10, E_t=1e10)
    with pytest.raises(errors.UnreachableLiftError, match="achievable lift range"):
        wingctl.trim(0.2, 0.0, stiff)


# -- the CLI's option registry ----------------------------------------------------------
def _subparsers():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


def _numeric_actions():
    for name, p in _subparsers().items():
        for a in p._actions:
            if a.option_strings and a.option_strings[-1] in OPTIONS and a.type is not None:
                yield name, p, a


def test_every_typed_option_comes_from_the_registry():
    # no command converts a number on its own: every option with a type is a registry
    # option (so its range is checked and its help generated from one definition)
    for name, p in _subparsers().items():
        for a in p._actions:
            if a.type is not None:
                assert a.option_strings[-1] in OPTIONS, (name, a.option_strings)


@pytest.mark.parametrize(
    "command, flag",
    [(c, a.option_strings[-1]) for c, _, a in _numeric_actions()],
    ids=lambda x: str(x),
)
def test_help_states_unit_range_and_the_true_default(command, flag):
    p = _subparsers()[command]
    action = next(a for a in p._actions if flag in a.option_strings)
    opt = OPTIONS[flag]
    text = " ".join(p.format_help().split())
    line = " ".join(action.help.split())
    assert line in text  # rendered as written
    assert f"valid {opt.range_text()}" in line
    if opt.unit:
        assert f", {opt.unit};" in line
    if action.required:
        assert line.endswith("(required)")
        return
    m = re.search(r"\(default (\S+?)\)$", line)
    if m:  # a stated value: it is the parser's default, to the digit
        assert opt.parse(m.group(1)) == action.default
    else:  # a described default (None or an empty list until the command fills it)
        assert re.search(r"\(default: [^)]+\)$", line), line
        assert action.default in (None, [])


@pytest.mark.parametrize("flag", list(OPTIONS))
def test_just_outside_each_bound_is_refused_and_the_bound_itself_obeys_the_interval(flag):
    opt = OPTIONS[flag]
    for bound, is_open, outward in ((opt.lo, opt.lo_open, -1), (opt.hi, opt.hi_open, 1)):
        if not math.isfinite(bound):
            continue
        step = 1 if opt.integer else max(abs(bound) * 1e-6, 1e-9)
        outside = bound + outward * step
        with pytest.raises(argparse.ArgumentTypeError, match="outside the valid range"):
            opt.parse(repr(outside))
        if is_open:
            with pytest.raises(argparse.ArgumentTypeError):
                opt.parse(repr(bound))
        else:
            assert opt.parse(str(int(bound)) if opt.integer else repr(bound)) == bound


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(sorted(OPTIONS)), st.floats(allow_nan=True, allow_infinity=True))
def test_any_number_is_either_accepted_in_range_or_refused_naming_the_range(flag, x):
    opt = OPTIONS[flag]
    text = repr(x)
    try:
        v = opt.parse(text)
    except argparse.ArgumentTypeError as exc:
        msg = str(exc)
        assert msg.startswith(flag), msg
        assert "must be finite" in msg or "must be an integer" in msg or opt.range_text() in msg, (
            msg
        )
    else:
        assert math.isfinite(v) and opt.lo <= v <= opt.hi
        assert not opt.integer or isinstance(v, int)


def test_the_alpha_range_is_the_simulation_checks_range():
    from wingctl.params.bounds import ALPHA_LIMIT

    assert (OPTIONS["--alpha"].lo, OPTIONS["--alpha"].hi) == (-ALPHA_LIMIT, ALPHA_LIMIT)


def test_the_dt_bound_resolves_the_gusts():
    # the --dt bound is justified by the metrics: at 0.1 s the lift RMSE of a gust run
    # is within 1 % of the 0.02 s default (at 1 s it moves by about 2 %); the 1-cosine
    # of the shortest default gust (1 s) is then sampled 10 times
    from wingctl.studies.montecarlo import Uncertainty, montecarlo

    assert OPTIONS["--dt"].hi <= Uncertainty().duration[0] / 10
    fine = montecarlo(3, seed=3, workers=1, dt=0.02, progress=False)
    coarse = montecarlo(3, seed=3, workers=1, dt=OPTIONS["--dt"].hi, progress=False)
    np.testing.assert_allclose(coarse["lift_rmse"], fine["lift_rmse"], rtol=1e-2)


def test_a_default_outside_its_range_is_a_bug_at_registration():
    from wingctl.cli.options import add_numeric

    with pytest.raises(errors.ParameterError):
        add_numeric(argparse.ArgumentParser(), "--dt", default=1.0)


# -- CLI: argv (with {dir}, {good} placeholders), message fragment ---------------------
@pytest.fixture
def files(tmp_path):
    t = np.round(np.arange(0.0, 2.0 + 1e-9, 0.01), 2)
    good = tmp_path / "good.csv"
    good.write_text("t,alpha\n" + "".join(f"{float(x)!r},0.02\n" for x in t))
    (tmp_path / "e300.toml").write_text("[material]\nE_w = 1e300\n")
    (tmp_path / "tiny_r.toml").write_text("[observer]\nR = 1e30\n")
    return {"good": good, "dir": tmp_path}


SIM = ["simulate", "--alpha", "{good}", "-o", "{dir}/o.csv"]
MC = ["montecarlo", "--n", "2", "--workers", "1", "--no-progress"]
RANGE_CASES = {
    "analyse alpha in degrees": (
        ["analyse", "--alpha", "5"],
        "--alpha = 5.0 rad is outside the valid range [-pi/2, pi/2] rad (angles are in radians",
    ),
    "analyse alpha beyond pi/2": (["analyse", "--alpha", "-1.6"], "--alpha = -1.6 rad"),
    "analyse alpha with the envelope": (
        ["analyse", "--envelope", "--alpha", "0.1"],
        "--alpha is not used with --envelope",
    ),
    "analyse absurd lift reference": (
        ["analyse", "--lift-ref", "1e12"],
        "--lift-ref = 1000000000000.0 N is outside the valid range [-1e+09, 1e+09] N",
    ),
    "analyse E_w of 1e300": (
        ["analyse", "--config", "{dir}/e300.toml"],
        "E_w = 1e+300 Pa is outside its valid range (0, 1e+10] Pa",
    ),
    "trim E_w of 1e300": (
        ["trim", "--lift-ref", "0.2", "--config", "{dir}/e300.toml"],
        "E_w = 1e+300 Pa is outside its valid range",
    ),
    "simulate R of 1e30": (
        [*SIM, "--config", "{dir}/tiny_r.toml"],
        "R = 1e+30 rad^2 s is outside its valid range (0, 10000] rad^2 s",
    ),
    "trim alpha just beyond pi/2": (
        ["trim", "--lift-ref", "0.2", "--alpha", "1.5708"],
        "outside the valid range [-pi/2, pi/2] rad",
    ),
    "montecarlo dt coarser than the gusts": (
        [*MC, "--dt", "0.5"],
        "--dt = 0.5 s is outside the valid range [0.0001, 0.1] s",
    ),
    "montecarlo dt beyond the gust train": ([*MC, "--dt", "100"], "--dt = 100.0 s"),
    "montecarlo dt of zero": ([*MC, "--dt", "0"], "--dt = 0.0 s is outside"),
    "montecarlo dt infinite": ([*MC, "--dt", "inf"], "--dt must be finite"),
    "montecarlo negative seed": (
        [*MC, "--seed", "-1"],
        "--seed = -1 is outside the valid range [0, 4294967295]",
    ),
    "montecarlo seed beyond 2^32": ([*MC, "--seed", str(SEED_MAX + 1)], "[0, 4294967295]"),
    "montecarlo fractional seed": ([*MC, "--seed", "0.5"], "--seed must be an integer"),
    "montecarlo a billion runs": (
        ["montecarlo", "--n", "1000000000"],
        "--n = 1000000000 is outside the valid range [1, 1000000]",
    ),
    "montecarlo too many workers": (
        [*MC, "--workers", "100000"],
        "--workers = 100000 is outside the valid range [1, 1024]",
    ),
    "simulate noise std of ten radians": (
        [*SIM, "--noise-std", "10"],
        "--noise-std = 10.0 rad is outside the valid range [0, 1.5708] rad",
    ),
    "simulate noise rate of 10 MHz": (
        [*SIM, "--noise-std", "1e-3", "--noise-rate", "1e7"],
        "--noise-rate = 10000000.0 Hz is outside the valid range (0, 1e+06] Hz",
    ),
    "simulate zero noise rate": (
        [*SIM, "--noise-std", "1e-3", "--noise-rate", "0"],
        "--noise-rate = 0.0 Hz is outside the valid range (0, 1e+06] Hz",
    ),
    "simulate absurd lift reference": (
        [*SIM, "--lift-ref", "-1e10"],
        "--lift-ref = -10000000000.0 N is outside the valid range",
    ),
    "simulate absurd held pressure": (
        [*SIM, "--mode", "constant-pressure", "--pressure", "1e9"],
        "--pressure = 1000000000.0 Pa is outside the valid range [0, 1e+08] Pa",
    ),
    "simulate held pressure beyond the configuration's limit": (
        [*SIM, "--mode", "constant-pressure", "--pressure", "9e4"],
        "is outside the pressure range [0, 80000] Pa of the configuration 'paper wing'",
    ),
    "simulate seed beyond 2^32": ([*SIM, "--seed", "99999999999"], "[0, 4294967295]"),
    "simulate dropout not a number": (
        [*SIM, "--dropout", "a:b"],
        "--dropout 'a:b': --dropout must be a number, got 'a'",
    ),
    "simulate dropout with infinity": ([*SIM, "--dropout", "0:inf"], "must be finite"),
}


def _argv(template, files):
    return [a.format(dir=files["dir"], good=files["good"]) for a in template]


@pytest.fixture
def no_computation(monkeypatch):
    """Replace every command's computation by a function that fails the test."""
    import wingctl.analysis
    import wingctl.model.statics
    import wingctl.studies.montecarlo

    def computed(*args, **kwargs):
        raise AssertionError("the computation started before the input was checked")

    monkeypatch.setattr(wingctl.studies.montecarlo, "montecarlo", computed)
    monkeypatch.setattr(wingctl.analysis.Analyser, "analyse", computed)
    monkeypatch.setattr(wingctl.analysis, "envelope", computed)
    monkeypatch.setattr(wingctl.model.statics, "trim", computed)
    import sys

    monkeypatch.setattr(sys.modules["wingctl.sim.simulate"], "simulate", computed)
    monkeypatch.setattr(sys.modules["wingctl.sim"], "simulate", computed)


@pytest.mark.parametrize("case", list(RANGE_CASES))
def test_cli_out_of_range_exits_2_before_any_work(case, files, capsys, no_computation):
    template, fragment = RANGE_CASES[case]
    assert main(_argv(template, files)) == 2
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("wingctl: error: "), lines[0]
    assert fragment in lines[0], lines[0]
    assert out == ""
    assert not (files["dir"] / "o.csv").exists()
