"""Tests of the scenario footstep generators and their validation."""

import math

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.robots import load_robot_config
from loco_drake.walking.footstep_generation import (
    FIG_5_12_HEIGHT_CHANGES,
    FootstepLimits,
    clamp_foothold,
    curved_walk,
    long_step_walk,
    piecewise_constant_command,
    stairs_walk,
    straight_walk,
    turn_in_place,
    validate_footsteps,
    velocity_walk,
)
from loco_drake.walking.footsteps import LEFT, RIGHT


def _lateral_offsets(plan):
    """Lateral offset of foothold k in the frame of foothold k-1, signed to k's side."""
    out = []
    for k in range(1, plan.num_steps):
        yaw = plan.yaws[k - 1]
        d = plan.footholds[k, :2] - plan.footholds[k - 1, :2]
        lat = -math.sin(yaw) * d[0] + math.cos(yaw) * d[1]
        out.append(lat if plan.sides[k] == LEFT else -lat)
    return np.array(out)


def test_straight_walk_starts_and_ends_side_by_side():
    """Initial and final feet stand side by side; steps are step_length apart along x."""
    plan = straight_walk(num_steps=8, step_length=0.3, step_width=0.2)
    F = plan.footholds
    np.testing.assert_allclose(F[0, :2], [0.0, 0.1], atol=1e-12)
    np.testing.assert_allclose(F[1, :2], [0.0, -0.1], atol=1e-12)
    np.testing.assert_allclose(np.diff(F[1:-1, 0]), 0.3, atol=1e-12)
    assert F[-1, 0] == pytest.approx(F[-2, 0]) and plan.sides[-1] != plan.sides[-2]
    np.testing.assert_allclose(_lateral_offsets(plan), 0.2, atol=1e-12)


def test_long_steps_have_the_given_length():
    """long_step_walk spaces the walking footholds by exactly the requested step length."""
    plan = long_step_walk(step_length=0.6)
    np.testing.assert_allclose(np.diff(plan.footholds[1:-1, 0]), 0.6, atol=1e-12)


@pytest.mark.parametrize("radius", [1.2, -1.2])
def test_curved_walk_turns_without_crossing(radius):
    """On an arc the yaw follows the heading (Δψ = L/R per step) and the feet never cross."""
    plan = curved_walk(num_steps=14, step_length=0.25, radius=radius)
    dpsi = np.diff(plan.yaws[1:-1])
    np.testing.assert_allclose(dpsi, 0.25 / radius, atol=1e-12)
    assert _lateral_offsets(plan).min() > 0.15


@pytest.mark.parametrize("yaw_step", [math.radians(25), -math.radians(25)])
def test_turn_in_place_opens_with_the_turning_foot(yaw_step):
    """The foot on the turning side opens the turn; yaws differ by ≤ |Δψ|; no crossing."""
    plan = turn_in_place(num_steps=10, yaw_per_step=yaw_step)
    assert plan.sides[2] == (LEFT if yaw_step > 0 else RIGHT)
    assert np.abs(np.diff(plan.yaws)).max() <= abs(yaw_step) + 1e-12
    assert plan.yaws[-1] == pytest.approx(4 * yaw_step)
    assert _lateral_offsets(plan).min() > 0.15
    centres = 0.5 * (plan.footholds[-1] + plan.footholds[-2])
    np.testing.assert_allclose(centres[:2], 0.0, atol=1e-12)


def test_stairs_match_figure_5_12_and_fit_the_feet():
    """Tread heights follow the Fig. 5.12 differences; each foothold's sole lies on one tread."""
    plan, terrain = stairs_walk(tread_length=0.3)
    z = plan.footholds[:, 2]
    np.testing.assert_allclose(np.diff(z[1:-1]), FIG_5_12_HEIGHT_CHANGES, atol=1e-12)
    for p in plan.footholds:  # heel and toe of the 0.22 m sole on the same height
        h = terrain.height(np.array([p[0] - 0.11, p[0] + 0.11]), np.array([p[1], p[1]]))
        np.testing.assert_allclose(h, p[2], atol=1e-12)
    with pytest.raises(ConfigError, match="tread_length=0.2"):
        stairs_walk(tread_length=0.2)


def test_velocity_walk_matches_the_command_and_clamps():
    """Straight command gives v_x T steps; a too fast command is clamped to max_step_length."""
    limits = FootstepLimits(max_step_length=0.5)
    plan = velocity_walk(lambda t: (0.4, 0.0, 0.0), num_steps=8, step_time=0.8, limits=limits)
    np.testing.assert_allclose(np.diff(plan.footholds[1:-1, 0]), 0.32, atol=1e-12)
    fast = velocity_walk(lambda t: (2.0, 0.0, 0.0), num_steps=8, limits=limits)
    dist = np.linalg.norm(np.diff(fast.footholds, axis=0), axis=1)
    assert dist.max() == pytest.approx(0.5, abs=1e-9)


def test_velocity_walk_segments_turn_and_side_step_without_crossing():
    """Piecewise-constant turning and side-stepping commands keep the feet uncrossed."""
    cmd = piecewise_constant_command([[0.0, 0.2, 0.0, 0.0], [2.0, 0.1, 0.0, 0.6],
                                      [5.0, 0.0, -0.15, 0.0]])
    assert cmd(-1.0) == (0.0, 0.0, 0.0) and cmd(2.5) == (0.1, 0.0, 0.6)
    plan = velocity_walk(cmd, num_steps=14)
    assert _lateral_offsets(plan).min() >= FootstepLimits().min_step_width - 1e-9
    assert plan.yaws[-1] > 1.0  # turned left by about 0.6 rad/s × 3 s


def test_validation_names_step_and_value():
    """Crossed feet, over-long steps and NaN raise ConfigError naming the step index."""
    F = np.array([[0, 0.1, 0], [0, -0.1, 0], [0.3, 0.1, 0], [0.6, 0.05, 0]], float)
    sides = (LEFT, RIGHT, LEFT, RIGHT)
    with pytest.raises(ConfigError, match=r"footholds\[3\].*crosses"):
        validate_footsteps(F, sides)
    F[3, 1] = -0.1
    F[3, 0] = 1.2
    with pytest.raises(ConfigError, match=r"footholds\[3\].*max_step_length=0.75"):
        validate_footsteps(F, sides)
    F[3, 0] = np.nan
    with pytest.raises(ConfigError, match=r"footholds\[3\]=\[nan"):
        validate_footsteps(F, sides)
    F[3, 0] = 0.6
    validate_footsteps(F, sides)  # the corrected list passes


def test_clamp_keeps_the_swing_foot_on_its_side_and_in_reach():
    """A target across the stance foot's sagittal plane or too far is clamped onto the limits."""
    limits = FootstepLimits(max_step_length=0.6, min_step_width=0.12, max_step_width=0.4)
    stance, yaw = np.array([1.0, -0.1, 0.0]), math.radians(30)
    p = clamp_foothold(stance, yaw, [1.0, -0.2, 0.0], LEFT, limits)
    R = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    d = R.T @ (p[:2] - stance[:2])
    assert d[1] == pytest.approx(0.12)
    p = clamp_foothold(stance, yaw, [3.0, 0.5, 0.0], LEFT, limits)
    assert np.linalg.norm(p - stance) == pytest.approx(0.6)
    p = clamp_foothold(stance, 0.0, [1.2, -0.3, 0.0], RIGHT, limits)
    np.testing.assert_allclose(p, [1.2, -0.3, 0.0])  # inside: unchanged


def test_limits_from_robot():
    """Limits derived from the humanoid config scale with its leg length and sole width."""
    lim = FootstepLimits.from_robot(load_robot_config("loco_humanoid"))
    assert lim.max_step_length == pytest.approx(0.9 * 0.83)
    assert lim.min_step_width == pytest.approx(0.12)
