"""Closed-form DCM planning (5.34)–(5.45) and step-adjustment gains (5.64)–(5.67)."""

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from loco_drake.errors import ConfigError, InfeasibleError
from loco_drake.walking.dcm_plan import (
    DcmPlanner,
    first_affected_transition,
    plan_dcm,
    shape_function,
    step_adjustment_gains,
    step_adjustment_offset,
)

DZ = 0.8
G = 9.81
B = np.sqrt(DZ / G)


def random_plan_inputs(rng, steps=4):
    """Heel → toe → next heel walking with random constant phases and uneven heights."""
    waypoints, durations = [np.array([0.0, 0.0, 0.0])], []
    for k in range(steps):
        side = 0.1 if k % 2 else -0.1
        heel = np.array([0.3 * (k + 1), side, rng.uniform(-0.1, 0.2)]) + rng.normal(0, 0.02, 3)
        if rng.random() < 0.5:  # constant phase on the previous waypoint
            waypoints.append(waypoints[-1].copy())
            durations.append(rng.uniform(0.05, 0.4))
        waypoints.append(heel)
        durations.append(rng.uniform(0.05, 0.3))
        waypoints.append(heel + np.array([0.1, 0.0, rng.uniform(-0.02, 0.02)]))
        durations.append(rng.uniform(0.2, 0.6))
    return np.array(waypoints), np.array(durations)


def integrate_backwards(plan, ts):
    """ξ at ``ts`` by integrating ξ̇ = (ξ - r_vrp)/b backwards from the terminal value."""
    xi = plan.vrp(plan.duration)
    ts = np.asarray(ts)
    out = np.full((len(ts), 3), np.nan)
    times = plan.times
    for i in range(plan.num_transitions - 1, -1, -1):
        t0, t1 = times[i], times[i + 1]
        sol = solve_ivp(
            lambda t, y: (y - plan.vrp(t)) / plan.b,
            (t1, t0),
            xi,
            method="DOP853",
            rtol=1e-12,
            atol=1e-13,
            dense_output=True,
        )
        sel = (ts >= t0) & (ts <= t1)
        if np.any(sel):
            out[sel] = sol.sol(ts[sel]).T
        xi = sol.y[:, -1]
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sampled_dcm_matches_backward_integration(seed):
    """ξ from the closed form equals numerical integration of (5.39) from ξ_end (< 1e-6 m)."""
    rng = np.random.default_rng(seed)
    W, T = random_plan_inputs(rng)
    plan = plan_dcm(W, T, DZ)
    ts = np.sort(rng.uniform(0.0, plan.duration, 25))
    ref = integrate_backwards(plan, list(ts))
    xi = plan.sample_many(ts)[0]
    assert np.max(np.abs(xi - ref)) < 1e-6
    single = np.array([plan.sample(t)[0] for t in ts])
    np.testing.assert_allclose(single, xi, atol=1e-12)


def test_very_short_transitions_are_accurate():
    """Transitions much shorter than b (series form of s) still match integration."""
    W = np.array([[0, 0, 0], [0, 0, 0], [0.3, 0.1, 0.05], [0.3, 0.1, 0.05], [0.6, -0.1, 0]])
    T = np.array([0.4, 1e-3, 0.5, 0.02])
    plan = plan_dcm(W, T, DZ)
    ts = [0.0, 0.2, 0.4005, 0.6, 0.9, 0.91]
    ref = integrate_backwards(plan, ts)
    assert np.max(np.abs(plan.sample_many(ts)[0] - ref)) < 1e-6


@pytest.mark.parametrize("beta", [0.05, 0.5, 1.9, 2.1, 30.0, 3e3])
def test_shape_function_matches_its_integral(beta):
    """s(t) of (5.41) equals ∫_t^T e^{-(u-t)/b} φ(u/T) du / b on both sides of the switch."""
    T = B / beta
    phi = lambda u: (u / T) ** 3 * (10 - 15 * (u / T) + 6 * (u / T) ** 2)
    for tl in (0.0, 0.3 * T, 0.9 * T):
        exact, _ = quad(
            lambda u, tl=tl: np.exp(-(u - tl) / B) * phi(u) / B, tl, T, epsabs=1e-15, epsrel=1e-13
        )
        assert abs(shape_function(tl, T, B) - exact) < 1e-11


def test_continuity_and_terminal_constraint():
    """ξ is continuous across transitions, ξ_end,i = ξ_ini,i+1, and ξ_end,last = r_vrp,last."""
    W, T = random_plan_inputs(np.random.default_rng(3))
    plan = plan_dcm(W, T, DZ)
    np.testing.assert_allclose(plan.xi_end[:-1], plan.xi_ini[1:], atol=1e-15)
    v_last = W[-1] + [0, 0, DZ]
    np.testing.assert_allclose(plan.xi_end[-1], v_last, atol=1e-15)
    np.testing.assert_allclose(plan.sample(plan.duration)[0], v_last, atol=1e-12)
    for i in range(1, plan.num_transitions):
        t = plan.times[i]
        left = plan.sample(t - 1e-10)
        right = plan.sample(t)
        for a, b_ in zip(left, right):
            np.testing.assert_allclose(a, b_, atol=1e-8)
        np.testing.assert_allclose(right[0], plan.xi_ini[i], atol=1e-13)


def test_ecmp_is_c2_at_waypoints():
    """One-sided differences of value, rate and acceleration of the eCMP agree at waypoints."""
    W, T = random_plan_inputs(np.random.default_rng(4))
    plan = plan_dcm(W, T, DZ)
    for i in range(1, plan.num_transitions):
        t = plan.times[i]
        h = 1e-5 * min(T[i - 1], T[i])
        f = plan.ecmp
        scale = np.max(np.abs(W[i + 1] - W[i - 1])) / min(T[i - 1], T[i]) ** 2
        np.testing.assert_allclose(f(t - 1e-12), f(t), atol=1e-9)
        d1_left, d1_right = (f(t) - f(t - h)) / h, (f(t + h) - f(t)) / h
        assert np.max(np.abs(d1_left - d1_right)) < 1e-2 * scale * min(T[i - 1], T[i])
        d2_left = (f(t) - 2 * f(t - h) + f(t - 2 * h)) / h**2
        d2_right = (f(t + 2 * h) - 2 * f(t + h) + f(t)) / h**2
        assert np.max(np.abs(d2_left - d2_right)) < 1e-2 * scale
        np.testing.assert_allclose(plan.ecmp_rate(t - h), plan.ecmp_rate(t + h), atol=1e-3)
        acc_jump = plan.ecmp_acceleration(t - h) - plan.ecmp_acceleration(t + h)
        assert np.max(np.abs(acc_jump)) < 1e-3 * scale


def test_ecmp_derivatives_match_finite_differences():
    """ecmp_rate and ecmp_acceleration are the derivatives of ecmp inside transitions."""
    W, T = random_plan_inputs(np.random.default_rng(5))
    plan = plan_dcm(W, T, DZ)
    h = 1e-6
    for t in np.random.default_rng(6).uniform(0.01, plan.duration - 0.01, 20):
        fd = (plan.ecmp(t + h) - plan.ecmp(t - h)) / (2 * h)
        np.testing.assert_allclose(plan.ecmp_rate(t), fd, atol=1e-6)
        fd2 = (plan.ecmp_rate(t + h) - plan.ecmp_rate(t - h)) / (2 * h)
        np.testing.assert_allclose(plan.ecmp_acceleration(t), fd2, atol=1e-4)


def test_xi_dot_is_derivative_of_xi():
    """ξ̇ from sample equals a central difference of ξ (and the VRP is ecmp + dz ẑ)."""
    W, T = random_plan_inputs(np.random.default_rng(7))
    plan = plan_dcm(W, T, DZ)
    h = 1e-6
    for t in np.random.default_rng(8).uniform(0.0, plan.duration, 30):
        _xi, xid, vrp = plan.sample(t)
        fd = (plan.dcm(t + h) - plan.dcm(t - h)) / (2 * h)
        np.testing.assert_allclose(xid, fd, atol=1e-6)
        np.testing.assert_allclose(vrp, plan.ecmp(t) + [0, 0, DZ], atol=1e-14)


def test_clamping_and_transition_index():
    """Times outside [0, duration] are clamped; a boundary belongs to the next transition."""
    W, T = random_plan_inputs(np.random.default_rng(9), steps=2)
    plan = plan_dcm(W, T, DZ)
    for a, b_ in zip(plan.sample(-1.0), plan.sample(0.0)):
        np.testing.assert_array_equal(a, b_)
    _xi, xid, _ = plan.sample(plan.duration + 5.0)
    np.testing.assert_allclose(xid, 0.0, atol=1e-12)
    assert plan.transition_index(plan.times[1]) == 1
    assert plan.transition_index(plan.times[1] - 1e-9) == 0
    assert plan.transition_index(-3.0) == 0
    assert plan.transition_index(plan.duration) == plan.num_transitions - 1
    assert plan.times[0] == 0.0 and plan.times.shape == (len(W),)
    assert plan.xi_ini.shape == plan.xi_end.shape == (len(W) - 1, 3)


def test_planner_and_unvalidated_path_agree_with_plan_dcm():
    """DcmPlanner.plan (validated or not) gives the same plan as plan_dcm."""
    W, T = random_plan_inputs(np.random.default_rng(10))
    ref = plan_dcm(W, T, DZ)
    for plan in (
        DcmPlanner(DZ).plan(W, T),
        DcmPlanner(DZ).plan(W, T, validate=False),
        plan_dcm(W.tolist(), list(T), DZ, validate=False),
    ):
        np.testing.assert_array_equal(plan.xi_ini, ref.xi_ini)
    W2 = W.copy()
    W[:] = 0.0  # the plan keeps its own copy
    np.testing.assert_array_equal(ref.ecmp_waypoints, W2)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"ecmp_waypoints": np.zeros((1, 3)), "durations": np.zeros(0)}, "at least 2"),
        ({"ecmp_waypoints": np.zeros((3, 2)), "durations": [0.1, 0.1]}, "ecmp_waypoints"),
        ({"ecmp_waypoints": np.zeros((3, 3)), "durations": [0.1]}, "durations"),
        ({"ecmp_waypoints": [[0, 0, 0], [np.nan, 0, 0]], "durations": [0.1]}, "ecmp_waypoints"),
        ({"ecmp_waypoints": [[0, 0, 0], [np.inf, 0, 0]], "durations": [0.1]}, "ecmp_waypoints"),
        ({"ecmp_waypoints": np.zeros((2, 3)), "durations": [np.inf]}, "durations"),
        ({"ecmp_waypoints": np.zeros((2, 3)), "durations": [np.nan]}, "durations"),
        ({"ecmp_waypoints": np.zeros((3, 3)), "durations": [0.1, 0.0]}, r"durations\[1\]=.*0\.0"),
        ({"ecmp_waypoints": np.zeros((3, 3)), "durations": [-0.1, 0.1]}, r"durations\[0\]"),
        ({"ecmp_waypoints": "abc", "durations": [0.1]}, "ecmp_waypoints"),
        ({"ecmp_waypoints": np.zeros((2, 3)), "durations": ["x"]}, "durations"),
        ({"ecmp_waypoints": np.zeros((2, 3)), "durations": [0.1], "dz_vrp": 0.0}, "dz_vrp=0.0"),
        ({"ecmp_waypoints": np.zeros((2, 3)), "durations": [0.1], "dz_vrp": -1}, "dz_vrp=-1"),
        ({"ecmp_waypoints": np.zeros((2, 3)), "durations": [0.1], "dz_vrp": np.nan}, "dz_vrp"),
        ({"ecmp_waypoints": np.zeros((2, 3)), "durations": [0.1], "g": 0.0}, "g=0.0"),
        ({"ecmp_waypoints": np.zeros((2, 3)), "durations": [0.1], "g": -9.81}, "g=-9.81"),
    ],
)
def test_bad_input_raises_config_error(kwargs, match):
    """Each bad input raises ConfigError (a ValueError) naming the field and value."""
    kwargs = {"dz_vrp": DZ, **kwargs}
    with pytest.raises(ConfigError, match=match):
        plan_dcm(**kwargs)
    with pytest.raises(ValueError):
        plan_dcm(**kwargs)


MASKS = [
    np.array([0, 0, 1, 1, 0, 0, 0, 0, 0], bool),
    np.array([0, 0, 0, 1, 1, 1, 1, 1, 1], bool),
    np.array([1, 0, 0, 0, 0, 0, 0, 0, 0], bool),
    np.array([0, 0, 0, 0, 0, 0, 0, 0, 1], bool),
]


@pytest.mark.parametrize("mask", MASKS)
def test_step_adjustment_gains_match_replanning(mask):
    """α_i equals the finite-difference change of ξ_ini,i when the masked waypoints shift."""
    rng = np.random.default_rng(11)
    W = rng.normal(0, 0.3, (9, 3))
    T = rng.uniform(0.05, 0.5, 8)
    plan = plan_dcm(W, T, DZ)
    alpha = step_adjustment_gains(plan, mask)
    delta = np.array([0.013, -0.021, 0.007])
    shifted = plan_dcm(W + mask[:, None] * delta, T, DZ)
    fd = (shifted.xi_ini - plan.xi_ini) / delta
    np.testing.assert_allclose(fd, np.repeat(alpha[:, None], 3, axis=1), atol=1e-9)
    assert np.any(np.abs(alpha) > 1e-3)


def test_step_adjustment_offset_cancels_dcm_error():
    """Shifting by Δr = Δξ/α_FA (5.67) moves ξ_ini of the first affected transition by Δξ."""
    rng = np.random.default_rng(12)
    W, T = rng.normal(0, 0.3, (9, 3)), rng.uniform(0.1, 0.5, 8)
    mask = np.array([0, 0, 0, 1, 1, 1, 1, 1, 1], bool)
    plan = plan_dcm(W, T, DZ)
    fa = first_affected_transition(mask)
    assert fa == 2
    alpha = step_adjustment_gains(plan, mask)
    err = np.array([0.03, -0.05, 0.01])
    dr = step_adjustment_offset(err, alpha[fa])
    new = plan_dcm(W + mask[:, None] * dr, T, DZ)
    np.testing.assert_allclose(new.xi_ini[fa] - plan.xi_ini[fa], err, atol=1e-12)
    np.testing.assert_allclose(
        new.xi_ini[:fa], plan.xi_ini[:fa] + alpha[:fa, None] * dr, atol=1e-12
    )


def test_step_adjustment_rejects_tiny_gain_and_bad_mask():
    """A gain |α| below min_alpha, a non-bool or wrong-size mask are rejected."""
    with pytest.raises(InfeasibleError, match="alpha_first_affected"):
        step_adjustment_offset([0.1, 0, 0], 1e-9)
    plan = plan_dcm(np.zeros((3, 3)), [0.2, 0.2], DZ)
    with pytest.raises(ConfigError, match="adjustable"):
        step_adjustment_gains(plan, np.ones(2, bool))
    with pytest.raises(ConfigError, match="adjustable"):
        step_adjustment_gains(plan, np.ones(3))
    with pytest.raises(ConfigError, match="adjustable"):
        first_affected_transition(np.zeros(3, bool))
