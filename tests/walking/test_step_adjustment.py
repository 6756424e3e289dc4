"""Point-foot step adjustment (§5.4.1, (5.87)) and waypoint shifts (5.64)."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from loco_drake.errors import ConfigError, InfeasibleError
from loco_drake.walking.step_adjustment import (
    adjust_waypoints,
    adjusted_foothold,
    ideal_constant_vrp,
    predict_state,
    project_ecmp_point_foot,
)

G, DZ = 9.81, 0.8
B = np.sqrt(DZ / G)


def crater(x, y):
    """Crater-like ground: heights between about -0.1 and +0.5 m."""
    r2 = np.asarray(x) ** 2 + np.asarray(y) ** 2
    return 0.5 * (1 - np.exp(-r2 / 2.0)) - 0.1 + 0.05 * np.sin(3 * np.asarray(x))


def test_projection_lies_on_leg_line_and_is_closest():
    """The projected eCMP is on the CoM→foot line and its residual is orthogonal to it."""
    rng = np.random.default_rng(0)
    for _ in range(20):
        com = rng.normal([0, 0, 0.9], 0.1)
        foot = rng.normal([0, 0, 0], 0.2)
        axis = (foot - com) / np.linalg.norm(foot - com)
        desired = com + 0.5 * axis + rng.normal(0, 0.1, 3)
        r = project_ecmp_point_foot(com, foot, desired)
        np.testing.assert_allclose(np.cross(r - com, axis), 0.0, atol=1e-12)
        assert abs((desired - r) @ axis) < 1e-12
        force_dir = com - r  # F_ext ∝ x - r_ecmp pushes away from the foot
        assert force_dir @ (com - foot) > 0
    on_line = np.array([0.0, 0.0, 0.9]) + 0.3 * np.array([0, 0, -1.0])
    np.testing.assert_allclose(project_ecmp_point_foot([0, 0, 0.9], [0, 0, 0], on_line), on_line)


def test_projection_above_com_gives_free_fall():
    """A desired eCMP beyond the CoM (a pulling leg force) maps to the CoM: zero force."""
    com, foot = np.array([0.1, 0.0, 0.9]), np.array([0.0, 0.1, 0.0])
    r = project_ecmp_point_foot(com, foot, com + np.array([0.05, 0.0, 0.3]))
    np.testing.assert_array_equal(r, com)
    with pytest.raises(ConfigError, match="coincides"):
        project_ecmp_point_foot(com, com, foot)


def test_predict_state_matches_integration():
    """Constant-eCMP prediction equals integration of ẍ = (x - r_vrp)/b² (1e-9)."""
    x0, xd0 = np.array([0.0, 0.05, 0.85]), np.array([0.4, -0.1, 0.05])
    ecmp = np.array([0.1, 0.0, 0.02])
    vrp = ecmp + [0, 0, DZ]
    sol = solve_ivp(
        lambda t, y: np.concatenate([y[3:], (y[:3] - vrp) / B**2]),
        (0, 0.4),
        np.concatenate([x0, xd0]),
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
    )
    x, xd, xi = predict_state(x0, xd0, ecmp, B, 0.4, G)
    np.testing.assert_allclose(x, sol.y[:3, -1], atol=1e-9)
    np.testing.assert_allclose(xd, sol.y[3:, -1], atol=1e-9)
    np.testing.assert_allclose(xi, x + B * xd, atol=1e-12)
    x, xd, _ = predict_state(x0, xd0, ecmp, B, 0.0, G)
    np.testing.assert_allclose(x, x0)


def test_ideal_vrp_carries_dcm_to_its_end():
    """Holding the ideal constant VRP for step_time moves ξ_ini exactly to ξ_end."""
    xi_ini, xi_end = np.array([0.2, 0.05, 0.82]), np.array([0.5, -0.1, 0.9])
    vrp = ideal_constant_vrp(xi_ini, xi_end, 0.5, B)
    x0 = np.array([0.1, 0.0, 0.8])
    xd0 = (xi_ini - x0) / B
    _, _, xi = predict_state(x0, xd0, vrp - [0, 0, DZ], B, 0.5, G)
    np.testing.assert_allclose(xi, xi_end, atol=1e-12)


@pytest.mark.parametrize("ground", [lambda x, y: np.full_like(x, 0.1), crater])
def test_foothold_is_on_ground_and_on_the_leg_line(ground):
    """The foothold lies on z = h(x, y) and on the ray from the CoM through the ideal eCMP."""
    x0 = np.array([0.3, 0.1, 0.85 + float(crater(0.3, 0.1))])
    xi_ini = x0 + np.array([0.15, -0.05, 0.0])
    xi_end = xi_ini + np.array([0.3, -0.15, 0.05])
    foot = adjusted_foothold(x0, xi_ini, xi_end, 0.5, B, DZ, ground, max_reach=2.0)
    assert abs(foot[2] - float(ground(np.array([foot[0]]), np.array([foot[1]]))[0])) < 1e-12
    ecmp = ideal_constant_vrp(xi_ini, xi_end, 0.5, B) - [0, 0, DZ]
    axis = (ecmp - x0) / np.linalg.norm(ecmp - x0)
    np.testing.assert_allclose(np.cross(foot - x0, axis), 0.0, atol=1e-8)
    assert (foot - x0) @ axis > 0


def test_flat_ground_intersection_is_analytic():
    """On flat ground z = c the foothold is x0 + λu with λ = (c - z0)/u_z."""
    x0 = np.array([0.0, 0.0, 0.8])
    xi_ini, xi_end = np.array([0.1, 0.0, 0.8]), np.array([0.35, 0.1, 0.8])
    foot = adjusted_foothold(x0, xi_ini, xi_end, 0.5, B, DZ, lambda x, y: 0 * x - 0.05)
    ecmp = ideal_constant_vrp(xi_ini, xi_end, 0.5, B) - [0, 0, DZ]
    u = (ecmp - x0) / np.linalg.norm(ecmp - x0)
    np.testing.assert_allclose(foot, x0 + (-0.05 - 0.8) / u[2] * u, atol=1e-9)


def test_unreachable_ground_raises_infeasible():
    """A ray pointing up, a too short reach and a CoM under ground are infeasible."""
    flat = lambda x, y: 0 * x
    x0 = np.array([0.0, 0.0, 0.8])
    with pytest.raises(InfeasibleError, match="max_reach"):
        adjusted_foothold(x0, [0.1, 0, 0.8], [0.3, 0, 0.8], 0.5, B, DZ, flat, max_reach=0.3)
    with pytest.raises(InfeasibleError, match="does not meet"):  # eCMP above the CoM
        adjusted_foothold(x0, [0.0, 0, 2.0], [0.0, 0, 3.0], 0.5, B, DZ, flat)
    with pytest.raises(InfeasibleError, match="not above"):
        adjusted_foothold(x0, [0.1, 0, 0.8], [0.3, 0, 0.8], 0.5, B, DZ, lambda x, y: 0 * x + 1)


def test_adjust_waypoints_shifts_only_masked_rows():
    """Masked waypoints move by Δr, the others and the input stay as they were."""
    W = np.arange(12.0).reshape(4, 3)
    mask = np.array([False, True, False, True])
    out = adjust_waypoints(W, mask, [0.1, -0.2, 0.3])
    np.testing.assert_allclose(out[mask] - W[mask], [[0.1, -0.2, 0.3]] * 2)
    np.testing.assert_array_equal(out[~mask], W[~mask])
    assert W[1, 0] == 3.0
    with pytest.raises(ConfigError, match="adjustable"):
        adjust_waypoints(W, [1, 0, 0, 1], [0, 0, 0])
