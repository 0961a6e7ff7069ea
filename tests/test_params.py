import dataclasses
import math

import pytest

import wingctl
from wingctl import PAPER, ParameterError, WingParams
from wingctl.model.consistency import check_wing
from wingctl.model.stiffness import tail_stiffness


def test_defaults_are_the_papers_constants():
    p = WingParams()
    assert (p.L_R, p.L_T, p.w, p.r) == (0.0785, 0.1165, 0.12, 0.0075)
    assert (p.rho, p.rho_f, p.U) == (1064.6, 998.0, 0.2)
    assert (p.E_w, p.E_t, p.d, p.tau_p) == (100e3, 1.7e6, 0.1, 1.0)
    assert p.h_poly == (-1.362e-2, -5.626e-4, 1.419e-2)
    assert p.I_t_poly == (4.058e-23, -2.030e-18, 4.125e-14, 2.129e-9)
    assert p.theta_nat == math.pi / 4 and p.n_tubes == 2
    assert (p.F_theta, p.F_alpha, p.F_0) == (0.7244, 1.126, -0.1407)
    assert (p.tau_theta, p.tau_alpha, p.tau_0) == (-2.31e-2, -1.61e-2, 1.54e-2)
    assert (p.kp, p.ki, p.F_ref, p.P_hold) == (5e5, 5e5, 0.2, 53582.0)
    assert p.Q_diag == (1e-2, 1e-2, 1.0) and p.R == 1e-6
    assert PAPER == p


def test_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        PAPER.L_T = 1.0  # type: ignore[misc]


def test_every_field_documented_with_unit_and_source():
    doc = WingParams.__doc__
    for f in dataclasses.fields(WingParams):
        assert f.name in doc, f.name
        if f.name != "name":
            assert f.metadata["source"], f.name


@pytest.mark.parametrize(
    "field, value, fragment",
    [
        ("L_T", -0.1, "L_T = -0.1 m is outside its valid range (0, 10] m"),
        ("L_T", 0.0, "L_T"),
        ("rho", math.nan, "rho = nan"),
        ("U", math.inf, "U = inf"),
        ("n_tubes", 0, "n_tubes = 0"),
        ("n_tubes", 2.5, "n_tubes must be an integer"),
        ("theta_nat", 2.0, "theta_nat = 2.0 rad is outside its valid range (0, 1.5708]"),
        ("d", -1.0, "d = -1.0"),
        ("tau_p", 0.0, "tau_p"),
        ("R", 0.0, "R = 0.0"),
        ("Q_diag", (1e-2, -1.0, 1.0), "Q_diag[1] = -1.0"),
        ("Q_diag", (1.0, 1.0), "Q_diag must have 3 entries"),
        ("h_poly", "abc", "h_poly must be a sequence"),
        ("kp", True, "kp must be a real number"),
        ("F_theta", 0.0, "F_theta"),
        ("P_max", -5.0, "P_max"),
    ],
)
def test_bad_field_names_itself_and_range(field, value, fragment):
    with pytest.raises(ParameterError) as exc:
        WingParams(**{field: value})
    assert fragment in str(exc.value)
    assert field in str(exc.value)


def test_cross_field_checks():
    with pytest.raises(ParameterError, match=r"P_max = 1000\.0 Pa must be greater than P_min"):
        WingParams(P_min=2000.0, P_max=1000.0)
    with pytest.raises(ParameterError, match="h_poly"):
        WingParams(h_poly=(0.0, 0.0, -1e-3))
    # the checks that need derived physics live in the model layer, run by every block
    with pytest.raises(ParameterError, match="tail stiffness k"):
        check_wing(WingParams(r=0.02))
    with pytest.raises(ParameterError, match="tail stiffness k"):
        wingctl.wing(WingParams(r=0.02))
    with pytest.raises(ParameterError, match="tau_theta"):
        check_wing(WingParams(tau_theta=-1.0))
    with pytest.raises(ParameterError, match="tau_theta"):
        wingctl.closed_loop(WingParams(tau_theta=-1.0))


def test_replace_revalidates():
    stiffer = PAPER.replace(E_w=2e5)
    assert tail_stiffness(stiffer) == pytest.approx(2 * tail_stiffness(PAPER), rel=1e-12)
    with pytest.raises(ParameterError, match="E_w"):
        PAPER.replace(E_w=-1.0)


def test_toml_round_trip(tmp_path):
    p = PAPER.replace(name="stiff tail", E_w=150e3, n_tubes=3, Q_diag=(1e-3, 1e-2, 2.0))
    path = tmp_path / "wing.toml"
    text = p.to_toml(path)
    # sources cite the paper's printed equation numbers, never a LaTeX label (issue 14)
    assert "[geometry]" in text and "Eq. (11)" in text and "wingstiffness" not in text
    assert WingParams.from_toml(path) == p


def test_toml_partial_and_flat(tmp_path):
    path = tmp_path / "w.toml"
    path.write_text('name = "x"\nE_w = 2e5\n[actuator]\ntau_p = 0.5\n')
    p = WingParams.from_toml(path)
    assert (p.name, p.E_w, p.tau_p, p.L_T) == ("x", 2e5, 0.5, PAPER.L_T)


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("foo = 1\n", "unknown key 'foo'"),
        ("[geometry]\nbar = 1\n", "unknown key geometry.'bar'"),
        ("[nonsense]\nL_T = 1\n", "unknown section [nonsense]"),
        ("[material]\nL_T = 0.1\n", "key 'L_T' belongs in [geometry]"),
        ('[geometry]\nL_T = "long"\n', "L_T must be a real number"),
        ("[geometry]\nn_tubes = 2.0\n", "n_tubes must be an integer"),
        ("[geometry]\nL_T = -1\n", "L_T = -1"),
        ("L_T = 0.1\nL_T = 0.2\n", "malformed TOML"),
        ("L_T = 0.1\n[geometry]\nL_T = 0.2\n", "given twice"),
    ],
)
def test_bad_toml(tmp_path, text, fragment):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ParameterError) as exc:
        WingParams.from_toml(path)
    assert fragment in str(exc.value)
    assert str(path) in str(exc.value)


def test_describe_lists_units_and_ranges():
    rows = {r["name"]: r for r in WingParams.describe()}
    assert rows["L_T"]["unit"] == "m" and rows["L_T"]["range"] == "(0, 10]"
    assert rows["kp"]["source"] == "Sec. III-B"


def test_held_pressure_must_be_inside_the_limits():
    with pytest.raises(ParameterError, match=r"P_hold = 90000.0 Pa is outside the pressure range"):
        WingParams(P_hold=90e3)


def test_hydrodynamics_fields_default_to_the_paper_and_validate():
    p = WingParams()
    assert (p.hydro, p.gust_lift, p.span_factor) == ("quasi-steady", "kussner", 1.0)
    q = p.replace(hydro="unsteady", gust_lift="wagner", span_factor=0.44)
    assert (q.hydro, q.gust_lift, q.span_factor) == ("unsteady", "wagner", 0.44)
    with pytest.raises(ParameterError, match="hydro = 'steady' is not valid; valid: one of"):
        WingParams(hydro="steady")
    with pytest.raises(ParameterError, match="gust_lift = 1 is not valid"):
        WingParams(gust_lift=1)
    for bad in (0.0, 1.5, math.nan):
        with pytest.raises(ParameterError, match="span_factor"):
            WingParams(span_factor=bad)
    rows = {r["name"]: r for r in WingParams.describe()}
    assert rows["hydro"]["range"] == "one of 'quasi-steady', 'unsteady'"
    assert rows["span_factor"]["range"] == "(0, 1]"


def test_hydrodynamics_fields_round_trip_through_toml(tmp_path):
    p = PAPER.replace(hydro="unsteady", gust_lift="wagner", span_factor=0.5)
    path = tmp_path / "wet.toml"
    text = p.to_toml(path)
    assert '[hydrodynamics]\nhydro = "unsteady"' in text
    assert WingParams.from_toml(path) == p
    path.write_text('[hydrodynamics]\ngust_lift = "sears"\n')
    with pytest.raises(ParameterError, match="gust_lift = 'sears' is not valid") as exc:
        WingParams.from_toml(path)
    assert str(path) in str(exc.value)


def test_json_null_stands_for_inf_only_where_inf_is_valid():
    """A calibration result's config comes from JSON, which writes inf as null: T_alpha =
    null is the paper's "no leak" (inf); null in any other field is still an error."""
    from wingctl.params.toml import params_from_dict

    p = params_from_dict(WingParams, {"observer": {"T_alpha": None}}, "result.json")
    assert p.T_alpha == math.inf and p == WingParams()
    with pytest.raises(ParameterError, match="E_w"):
        params_from_dict(WingParams, {"material": {"E_w": None}}, "result.json")
