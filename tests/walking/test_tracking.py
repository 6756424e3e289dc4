"""DCM tracking (5.47)–(5.63) and leaning (5.77)–(5.86) in closed loop on the point mass."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from loco_drake.errors import ConfigError
from loco_drake.walking.dcm_plan import plan_dcm
from loco_drake.walking.tracking import (
    DcmTrackingGains,
    DcmTwoGainTrackingGains,
    dcm_from_state,
    desired_external_force,
    desired_external_force_xyz,
    desired_vrp,
    desired_vrp_two_gain,
    ecmp_from_force,
    external_force_from_vrp,
    force_from_ecmp,
    shifted_dcm_reference,
)

M, G, DZ = 60.0, 9.81, 0.8
B = np.sqrt(DZ / G)
G_VEC = np.array([0.0, 0.0, -G])


def walking_plan():
    W = np.array([[0, 0, 0], [0.3, 0.1, 0.05], [0.6, -0.1, 0.1], [0.9, 0.1, 0.0], [1.0, 0, 0]])
    return plan_dcm(W, [0.5, 0.5, 0.5, 0.5], DZ, G)


def simulate(force_fn, x0, xd0, t_end, ts, f_perturb=None):
    """Integrate m ẍ = F(t, x, ẋ) + m g_vec + F_p with tight tolerances."""
    f_perturb = np.zeros(3) if f_perturb is None else f_perturb

    def rhs(t, y):
        x, xd = y[:3], y[3:]
        return np.concatenate([xd, (force_fn(t, x, xd) + f_perturb) / M + G_VEC])

    sol = solve_ivp(
        rhs,
        (0, t_end),
        np.concatenate([x0, xd0]),
        method="DOP853",
        rtol=1e-11,
        atol=1e-12,
        t_eval=ts,
    )
    return sol.y[:3].T, sol.y[3:].T


def test_dcm_error_decays_at_rate_k_xi():
    """Under (5.63) the DCM error of the integrated point mass is Δξ₀ e^{-k_ξ t} (±1e-7 m)."""
    plan, k = walking_plan(), 3.0

    def force(t, x, xd):
        xi_ref, _, vrp_ref = plan.sample(t)
        return desired_external_force(x, dcm_from_state(x, xd, B), xi_ref, vrp_ref, B, k, M, G)

    err0 = np.array([0.04, -0.03, 0.02])
    x0 = np.array([0.0, 0.0, DZ])
    xd0 = (plan.sample(0)[0] + err0 - x0) / B
    ts = np.linspace(0, 1.9, 12)
    xs, xds = simulate(force, x0, xd0, 1.9, ts)
    for t, x, xd in zip(ts, xs, xds):
        err = dcm_from_state(x, xd, B) - plan.sample(t)[0]
        np.testing.assert_allclose(err, err0 * np.exp(-k * t), atol=1e-7)


def test_leaning_removes_steady_error_wrt_shifted_reference():
    """With a constant known F_p and (5.86), ξ - (ξ_ref - b²F_p/m) decays at k_ξ to zero."""
    plan, k = walking_plan(), 4.0
    f_p = np.array([10.0, 58.86, -20.0])

    def force(t, x, xd, lean=True):
        xi_ref, _, vrp_ref = plan.sample(t)
        xi = dcm_from_state(x, xd, B)
        return desired_external_force(
            x, xi, xi_ref, vrp_ref, B, k, M, G, f_perturb=f_p if lean else None
        )

    x0, xd0 = np.array([0.0, 0.0, DZ]), np.zeros(3)
    ts = np.linspace(0, 1.9, 10)
    xs, xds = simulate(force, x0, xd0, 1.9, ts, f_perturb=f_p)
    err0 = dcm_from_state(x0, xd0, B) - shifted_dcm_reference(plan.sample(0)[0], B, M, f_p)
    for t, x, xd in zip(ts, xs, xds):
        shifted = shifted_dcm_reference(plan.sample(t)[0], B, M, f_p)
        np.testing.assert_allclose(
            dcm_from_state(x, xd, B) - shifted, err0 * np.exp(-k * t), atol=1e-7
        )
    # Without leaning, (5.63) keeps a steady error b F_p/(m k) w.r.t. the unshifted reference.
    xs, xds = simulate(
        lambda t, x, xd: force(t, x, xd, lean=False), x0, xd0, 1.9, [1.9], f_perturb=f_p
    )
    err = dcm_from_state(xs[-1], xds[-1], B) - plan.sample(1.9)[0]
    np.testing.assert_allclose(err, B * f_p / (M * k), rtol=1e-2)


@pytest.mark.parametrize("l1, l2", [(-1 / B, -3.0), (-2.0, -5.0), (-6.0, -6.5)])
def test_two_gain_law_has_the_placed_eigenvalues(l1, l2):
    """The integrated DCM error under (5.52) is a combination of e^{λ1 t} and e^{λ2 t}."""
    r1, r2 = DcmTwoGainTrackingGains(l1, l2).vrp_gains(B)
    stand = np.array([0.1, 0.0, DZ])  # ξ_ref = r_vrp,ref = standing VRP

    def force(t, x, xd):
        vrp = desired_vrp_two_gain(x, dcm_from_state(x, xd, B), stand, stand, r1, r2)
        return external_force_from_vrp(x, vrp, B, M, G)

    ts = np.linspace(0, 1.5, 40)
    xs, xds = simulate(force, np.array([0.0, 0.05, DZ]), np.array([0.3, -0.2, 0.1]), 1.5, ts)
    err = dcm_from_state(xs, xds, B) - stand
    basis = np.stack([np.exp(l1 * ts), np.exp(l2 * ts)], axis=1)
    coef, *_ = np.linalg.lstsq(basis, err, rcond=None)
    assert np.max(np.abs(basis @ coef - err)) < 1e-8
    assert np.max(np.abs(err[0])) > 1e-2


def test_one_gain_law_is_the_two_gain_law_with_lambda1_minus_one_over_b():
    """(5.61) equals (5.52) with λ1 = -1/b, λ2 = -k_ξ, and the force encodes that VRP."""
    rng = np.random.default_rng(0)
    k = 2.5
    x, xi, xi_ref, vrp_ref = rng.normal(size=(4, 3))
    r1, r2 = DcmTwoGainTrackingGains(-1 / B, -k).vrp_gains(B)
    assert (r1, r2) == pytest.approx(DcmTrackingGains(k).vrp_gains(B), abs=1e-12)
    v1 = desired_vrp(xi, xi_ref, vrp_ref, B, k)
    np.testing.assert_allclose(desired_vrp_two_gain(x, xi, xi_ref, vrp_ref, r1, r2), v1, atol=1e-12)
    f = desired_external_force(x, xi, xi_ref, vrp_ref, B, k, M, G)
    np.testing.assert_allclose(ecmp_from_force(x, f, B, M) + [0, 0, DZ], v1, atol=1e-12)
    np.testing.assert_allclose(force_from_ecmp(x, ecmp_from_force(x, f, B, M), B, M), f, atol=1e-9)


def test_float_force_law_equals_the_array_law_exactly():
    """desired_external_force_xyz (plain floats, for a control tick) returns bit for bit the
    force of desired_external_force, with and without a perturbation estimate."""
    rng = np.random.default_rng(1)
    for _ in range(20):
        x, xi, xi_ref, vrp_ref, f_p = rng.normal(size=(5, 3))
        for f_hat in (None, 100.0 * f_p):
            expected = desired_external_force(x, xi, xi_ref, vrp_ref, B, 2.5, M, G, f_hat)
            got = desired_external_force_xyz(x.tolist(), xi.tolist(), xi_ref.tolist(),
                                             vrp_ref.tolist(), B, 2.5, M, G,
                                             None if f_hat is None else f_hat.tolist())
            assert got == expected.tolist()


def test_gains_are_validated():
    """k_ξ must be finite and > 0; the two eigenvalues finite and < 0."""
    for bad in (0.0, -1.0, np.nan, np.inf):
        with pytest.raises(ConfigError, match="k_xi"):
            DcmTrackingGains(bad)
    with pytest.raises(ConfigError, match="lambda2"):
        DcmTwoGainTrackingGains(-1.0, 0.5)
    with pytest.raises(ConfigError, match="lambda1"):
        DcmTwoGainTrackingGains(np.nan, -1.0)
