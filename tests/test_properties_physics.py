"""Property-based tests (hypothesis) of the physics, the blocks' algebra and the validation.

Example counts are kept modest (see ``FAST``) so the module runs in seconds.
"""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import wingctl
from wingctl import ParameterError, WingParams
from wingctl.model.consistency import check_wing
from wingctl.model.dynamics import generalized_force, horner, lift_torque, wing_constants
from wingctl.model.geometry import forward_kinematics, jacobian
from wingctl.model.lift import lift_force, lift_inverse
from wingctl.model.mass import MassModel, rotational_inertia
from wingctl.model.statics import equilibrium_theta
from wingctl.model.stiffness import tube_stiffness
from wingctl.model.thin_airfoil import camberline
from wingctl.observers.covariance import covariance_from_states, covariance_to_states

FAST = settings(max_examples=40, deadline=None)
PAPER = WingParams()
real = st.floats(allow_nan=False, allow_infinity=False)
factor = st.floats(0.5, 2.0)


@st.composite
def wings(draw):
    """Valid wings around the paper's: geometry, material and stiffness scaled."""
    try:
        return check_wing(
            PAPER.replace(
                L_T=PAPER.L_T * draw(factor),
                w=PAPER.w * draw(factor),
                rho=PAPER.rho * draw(factor),
                E_w=PAPER.E_w * draw(factor),
                E_t=PAPER.E_t * draw(factor),
                h_poly=tuple(c * draw(st.floats(0.8, 1.5)) for c in PAPER.h_poly),
                d=PAPER.d * draw(factor),
            )
        )
    except ParameterError:
        assume(False)


# -- mass ---------------------------------------------------------------------------------
@FAST
@given(wings(), st.floats(-math.pi, math.pi))
def test_mass_is_positive_and_even(p, theta):
    M = MassModel(p).scalar(theta)[0]
    # M = int m |J_xy|^2 + I s^2 ds: the translational part is >= 0, the rotational > 0
    floor = rotational_inertia(p)
    assert floor > 0.0
    assert M >= floor * (1.0 - 1e-12)
    assert M == pytest.approx(MassModel(p).scalar(-theta)[0], rel=1e-14)


# -- tube stiffness and the validation behind it --------------------------------------------
@FAST
@given(st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4))
def test_accepted_tube_fits_stiffen_with_pressure(scales):
    # perturb each I_t coefficient by up to +-100 %: WingParams either refuses the
    # fit or k_a is increasing on the whole pressure range
    coeffs = tuple(c * (1.0 + s) for c, s in zip(PAPER.I_t_poly, scales, strict=True))
    try:
        p = check_wing(PAPER.replace(I_t_poly=coeffs))
    except ParameterError as exc:
        assert "I_t_poly" in str(exc) or "tau_theta" in str(exc)
        return
    P = np.linspace(p.P_min, p.P_max, 2001)
    assert np.all(np.diff(tube_stiffness(P, p)) > 0.0)


@FAST
@given(st.floats(0.0, 80e3), st.floats(0.0, 80e3))
def test_paper_tube_stiffness_increases(P1, P2):
    assume(abs(P1 - P2) > 1e-3)  # Pa; dk_a/dP ~ 6e-7 N m/(rad Pa), far above rounding
    lo, hi = sorted((P1, P2))
    assert tube_stiffness(hi, PAPER) > tube_stiffness(lo, PAPER)


# -- equilibria ---------------------------------------------------------------------------
@FAST
@given(wings(), st.floats(0.0, 80e3), st.floats(-0.5, 0.5))
def test_equilibrium_is_the_unique_rest_point(p, P, alpha):
    # at rest the generalized force is affine in theta with slope k + n k_a + tau_theta
    # (> 0, checked by WingParams): one zero, the closed form
    c = wing_constants(p)
    th = float(equilibrium_theta(P, alpha, p))
    scale = c["k"] + horner(c["nka"], P)  # N m/rad: the size of the restoring torque per rad

    def N_at(theta):
        return generalized_force(theta, 0.0, P, c, 0.0, lift_torque(theta, alpha, c["tau"]))

    assert abs(N_at(th)) < 1e-12 * scale
    grid = np.linspace(-math.pi, math.pi, 201)
    N = np.array([N_at(g) for g in grid])
    assert np.all(np.diff(N) > 0.0)  # strictly increasing, so no other zero


@FAST
@given(st.floats(0.0, 80e3), st.floats(0.0, 80e3), st.floats(-math.pi / 2, math.pi / 2))
def test_equilibrium_increases_with_pressure(P1, P2, alpha):
    # d theta/dP = n k_a'(P) (theta_nat - theta)/(k + n k_a + tau_theta) > 0 while theta <
    # theta_nat, which holds for the paper's wing at every |alpha| <= pi/2
    assume(abs(P1 - P2) > 1.0)
    lo, hi = sorted((P1, P2))
    th_lo, th_hi = equilibrium_theta(lo, alpha, PAPER), equilibrium_theta(hi, alpha, PAPER)
    assert th_hi > th_lo and th_hi < PAPER.theta_nat


# -- geometry through theta = 0 -----------------------------------------------------------
def _second_difference(s, theta, h):
    J = [np.array(jacobian(s, theta + k * h, PAPER)[:2]) for k in (-1, 0, 1)]
    return np.abs(J[2] - 2 * J[1] + J[0])


@FAST
@given(st.floats(0.0, 1.0), st.floats(-0.05, 0.05), st.floats(1e-6, 1e-3))
def test_jacobian_is_smooth_through_zero(s, theta, h):
    # a second difference is bounded by h^2 max|J''| (|J''| <= L_T) plus rounding
    assert np.all(_second_difference(s, theta, h) <= PAPER.L_T * h * h + 1e-12)
    x, y, _ = forward_kinematics(s, 0.0, PAPER)
    Jx0, Jy0, _ = jacobian(s, 0.0, PAPER)
    assert (float(x), float(y)) == pytest.approx((PAPER.L_T * s, 0.0), abs=1e-15)
    assert (float(Jx0), float(Jy0)) == pytest.approx((0.0, -PAPER.L_T * s * s / 2), abs=1e-15)
    Jx1, Jy1, _ = jacobian(s, -theta, PAPER)
    Jx2, Jy2, _ = jacobian(s, theta, PAPER)
    assert float(Jx1) == -float(Jx2) and float(Jy1) == float(Jy2)  # odd and even in theta


@FAST
@given(st.floats(0.1, 1.0), st.sampled_from([-1.0, 1.0]), st.floats(-1e-8, 1e-8))
def test_jacobian_series_joins_the_closed_form(s, sign, eps):
    # straddle |s theta| = 2e-2, where the series branch hands over to the closed
    # form: a mismatch between them would show as a jump in the second difference
    # (the closed form there is good to ~1e-16/u^2 = 3e-13 relative)
    theta = sign * 2e-2 * (1.0 + eps) / s
    h = 2e-8 * abs(theta)
    assert np.all(_second_difference(s, theta, h) <= PAPER.L_T * h * h + 1e-13)


@FAST
@given(st.floats(0.0, 1.0), st.floats(1e-9, 1e-2))
def test_camberline_is_odd_in_theta_and_vanishes_at_zero(xi, theta):
    c = PAPER.L_R + PAPER.L_T * math.sin(theta) / theta  # chord, m
    x = xi * c
    y_pos, y_neg = camberline(x, theta, PAPER), camberline(x, -theta, PAPER)
    assert float(y_pos) == pytest.approx(-float(y_neg), abs=1e-16)
    # |y| <= (x - L_R)^2 |theta| / (2 L_T) (1 + theta^2): continuous, Lipschitz at 0
    bound = max(x - PAPER.L_R, 0.0) ** 2 * theta / (2 * PAPER.L_T) * (1 + theta**2)
    assert abs(float(y_pos)) <= bound + 1e-18
    assert float(camberline(x, 0.0, PAPER)) == 0.0


# -- lift inversion --------------------------------------------------------------------------
@FAST
@given(
    st.floats(-1.0, 1.0),
    st.floats(-math.pi / 2, math.pi / 2),
    st.floats(0.05, 5.0),
    st.floats(-5.0, 5.0),
    st.floats(-1.0, 1.0),
)
def test_lift_inversion_is_exact_on_the_fit(F, alpha, F_theta, F_alpha, F_0):
    p = PAPER.replace(F_theta=F_theta, F_alpha=F_alpha, F_0=F_0)
    th = lift_inverse(F, alpha, p)
    size = abs(F) + abs(F_alpha * alpha) + abs(F_0)
    # a few ulps; subnormal values round absolutely (their spacing is 5e-324: F_0 = 5e-324
    # with F = alpha = 0 gives a lift of one subnormal step)
    assert lift_force(th, alpha, p) == pytest.approx(F, abs=4e-16 * size + 1e-300)
    ref = wingctl.lift_inversion(p)
    assert float(ref.output(0.0, [], [F, alpha])[0]) == pytest.approx(
        th, abs=4e-16 * size + 1e-300
    )


# -- blocks' algebra --------------------------------------------------------------------------
@FAST
@given(real, st.floats(-10.0, 10.0), st.floats(-10.0, 10.0), st.booleans())
def test_controller_command_is_always_inside_the_limits(P_i, ref, meas, dropped):
    k = wingctl.pi_controller(dropout_fallback=True)
    u = [ref, math.nan if dropped else meas, meas]
    (P_cmd,) = k.output(0.0, [P_i], u)
    assert PAPER.P_min <= P_cmd <= PAPER.P_max
    assert all(math.isfinite(v) for v in k.dynamics(0.0, [P_i], u))


@FAST
@given(
    st.lists(st.floats(-1.0, 1.0), min_size=9, max_size=9),
    st.floats(0.2, 0.7),
    st.floats(-2.0, 2.0),
    st.floats(0.0, 80e3),
    st.floats(-0.3, 0.3),
)
def test_riccati_flow_points_into_the_positive_cone(entries, theta, theta_dot, P, alpha):
    # Sigma PSD with a null vector u: u^T Sigma' u = u^T Q u >= 0 (the A terms and the
    # measurement term vanish on u), so the exact flow cannot leave the PSD cone
    obs = wingctl.observer(Q=[[1e-2, 1e-3, 0], [1e-3, 1e-2, 0], [0, 0, 1.0]])
    L = np.array(entries).reshape(3, 3)
    lam, V = np.linalg.eigh(L @ L.T)
    assume(lam[1] > 1e-3 * lam[2])
    S = (V[:, 1:] * lam[1:]) @ V[:, 1:].T  # rank 2: V[:, 0] is its null vector
    u = V[:, 0]
    for y in (theta + 0.01, math.nan):  # measured and dropped
        d = obs.dynamics(0.0, np.r_[theta, theta_dot, alpha, covariance_to_states(S)], [y, P])
        Sd = covariance_from_states(np.array(d[3:]))
        assert np.array_equal(Sd, Sd.T)
        scale = np.abs(Sd).max() + 1.0
        Q = obs.model.info["Q"]
        assert u @ Sd @ u == pytest.approx(u @ Q @ u, abs=1e-12 * scale)
