"""Tests of point-foot projection, gait design, leg-length iteration and foot targets."""

import numpy as np
import pytest

from loco_drake.errors import ConfigError, InfeasibleError
from loco_drake.running import (
    BidInputs,
    GaitDesignConfig,
    avoid_leg_crossover,
    design_gait,
    footholds_from_command,
    plan_bid_inputs,
    plan_bid_with_leg_length_limit,
    project_to_point_foot,
    reference_pose,
    touchdown_leg_lengths,
)


def test_point_foot_projection_is_along_the_leg():
    """(6.46) keeps exactly the force component along CoM → foot and is idempotent."""
    rng = np.random.default_rng(20)
    for _ in range(10):
        com, foot, force = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3) * 100
        f = project_to_point_foot(force, com, foot)
        u = (foot - com) / np.linalg.norm(foot - com)
        np.testing.assert_allclose(np.cross(f, u), 0.0, atol=1e-9)
        assert f @ u == pytest.approx(force @ u)
        np.testing.assert_allclose(project_to_point_foot(f, com, foot), f, atol=1e-9)


@pytest.mark.parametrize("speed", [0.0, 0.5, 1.5, 3.0, 5.0, 6.0])
def test_gait_design_satisfies_its_inequalities(speed):
    """The designed gait meets (6.47)–(6.52): flight fraction, stride ≤ max, apex bound,
    touch-down leg length ≤ max, heights ≤ nominal."""
    cfg = GaitDesignConfig()  # TORO values of §6.8.2
    gait = design_gait(cfg, speed)
    g = 9.81
    apex_above = gait.apex_height - gait.touchdown_height
    assert gait.flight_time / (gait.stance_time + gait.flight_time) == pytest.approx(0.7)
    assert gait.flight_time == pytest.approx(np.sqrt(8 * apex_above / g))
    assert gait.stride <= cfg.max_stride + 1e-12
    assert apex_above <= cfg.nominal_apex_above_touchdown + 1e-12
    assert gait.touchdown_leg_length <= cfg.max_touchdown_leg_length + 1e-12
    assert gait.touchdown_height <= cfg.nominal_touchdown_height + 1e-12
    if speed > 0:
        assert apex_above <= g / 8 * (0.7 * cfg.max_stride / speed) ** 2 + 1e-12


def test_gait_design_names_the_violated_limit():
    """A speed whose stance travel cannot fit the leg raises InfeasibleError naming the
    leg-length limit; bad configuration raises ConfigError."""
    cfg = GaitDesignConfig(flight_fraction=0.2, max_stride=2.5, max_touchdown_leg_length=0.8)
    with pytest.raises(InfeasibleError, match="max_touchdown_leg_length"):
        design_gait(cfg, 8.0)
    with pytest.raises(ConfigError, match="flight_fraction"):
        GaitDesignConfig(flight_fraction=1.2)
    with pytest.raises(ConfigError, match="mean_speed"):
        design_gait(GaitDesignConfig(), -1.0)


def test_leg_length_iteration_respects_the_limit():
    """(6.53) lowers the touch-down heights until no previewed touch-down leg exceeds the
    limit, never raises them above the desired values, and leaves feasible plans alone."""
    case = {
        "com_position": [0.0, 0.0, 1.0],
        "com_velocity": [3.0, 0.0, 0.3],
        "phase": "flight",
        "time_in_phase": 0.05,
        "floor_heights": [0.0, 0.0, 0.0],
        "stance_times": 0.25,
        "apex_heights": 1.0,
        "touchdown_heights": 0.9,
        "desired_footholds": [[0.8, 0.1], [1.9, -0.1], [3.0, 0.1]],
        "terminal": "velocity",
    }
    inputs = BidInputs(**case)
    free = plan_bid_inputs(inputs)
    limit = 0.95 * touchdown_leg_lengths(free).max()
    plan = plan_bid_with_leg_length_limit(inputs, max_touchdown_leg_length=limit)
    assert plan.leg_length_iterations >= 1
    assert np.all(touchdown_leg_lengths(plan) <= limit * (1 + 1e-6))
    assert np.all(plan.touchdown_heights <= 0.9 + 1e-12)
    same = plan_bid_with_leg_length_limit(inputs, max_touchdown_leg_length=5.0)
    assert same.leg_length_iterations == 0
    np.testing.assert_allclose(same.coefficients, free.coefficients)


def test_command_footholds_follow_the_reference_path():
    """Targets from a joystick command lie half a step width left/right of the integrated
    reference path at the given instants, alternating sides (finite-difference check of the
    closed-form path)."""
    cmd = np.array([2.0, 0.3, 0.8])
    times = np.array([0.1, 0.6, 1.1, 1.6])
    targets, sides = footholds_from_command([1.0, -1.0], 0.4, cmd, times, 0.2, first_side=-1)
    ref, theta = reference_pose(np.array([1.0, -1.0]), 0.4, cmd, times)
    np.testing.assert_array_equal(sides, [-1, 1, -1, 1])
    normal = np.stack([-np.sin(theta), np.cos(theta)], axis=-1)
    np.testing.assert_allclose(np.einsum("ij,ij->i", targets - ref, normal), 0.1 * sides)
    h = 1e-6
    p1, _ = reference_pose(np.array([1.0, -1.0]), 0.4, cmd, times + h)
    p0, _ = reference_pose(np.array([1.0, -1.0]), 0.4, cmd, times - h)
    c, s = np.cos(theta), np.sin(theta)
    world_v = np.stack([c * 2.0 - s * 0.3, s * 2.0 + c * 0.3], axis=-1)
    np.testing.assert_allclose((p1 - p0) / (2 * h), world_v, atol=1e-6)


def test_crossover_avoidance_keeps_stance_foot_on_its_side():
    """In a sharp turn every stance foot ends up on its own side of the swing line by the
    clearance (Fig. 6.7); the first and last targets stay and a single violation is fixed
    by the minimal (perpendicular) shift."""
    targets, sides = footholds_from_command(
        [0.0, 0.0], 0.0, [0.5, 0.0, 6.0], np.array([0.0, 0.3, 0.6, 0.9]), 0.2
    )
    out = avoid_leg_crossover(targets, sides, 0.1)

    def margins(p):
        d = p[2:] - p[:-2]
        c = p[1:-1] - p[:-2]
        return sides[1:-1] * (d[:, 0] * c[:, 1] - d[:, 1] * c[:, 0]) / np.linalg.norm(d, axis=1)

    assert margins(targets).min() < 0.0  # the unadjusted turn crosses the legs
    assert margins(out).min() >= 0.1 - 1e-9
    np.testing.assert_allclose(out[[0, -1]], targets[[0, -1]])
    straight = np.array([[0.0, 0.1], [0.5, 0.05], [1.0, 0.1]])
    fixed = avoid_leg_crossover(straight, np.array([1, -1, 1]), 0.1)
    np.testing.assert_allclose(fixed[1], [0.5, 0.0], atol=1e-12)
    ok = np.array([[0.0, 0.1], [0.5, -0.1], [1.0, 0.1]])
    np.testing.assert_allclose(avoid_leg_crossover(ok, np.array([1, -1, 1]), 0.1), ok)
