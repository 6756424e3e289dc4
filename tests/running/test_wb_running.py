"""Kernels of whole-body running: receding swing quintic, swing step, scaled gait design."""

import numpy as np
import pytest

from loco_drake.errors import ConfigError, InfeasibleError
from loco_drake.running.wb_gait import (
    TORO_GAIT,
    GaitScaling,
    running_gait_for_speed,
    scaled_gait_design,
)
from loco_drake.running.wb_swing import (
    FootSwingState,
    RunningSwingParams,
    quintic_step,
    quintic_step_scalar,
    swing_step,
)


def test_quintic_step_meets_both_ends():
    """The quintic starts at (p0, v0, a0) and ends at (p1, v1, 0) after its duration."""
    rng = np.random.default_rng(0)
    p0, v0, a0, p1, v1 = rng.normal(size=(5, 3))
    T = 0.37
    p, v, a = quintic_step(p0, v0, a0, p1, v1, T, 1e-12)
    np.testing.assert_allclose([p, v, a], [p0, v0, a0], atol=1e-9)
    p, v, a = quintic_step(p0, v0, a0, p1, v1, T, T * (1 - 1e-12))
    np.testing.assert_allclose(p, p1, atol=1e-9)
    np.testing.assert_allclose(v, v1, atol=1e-8)
    np.testing.assert_allclose(a, 0.0, atol=1e-7)


def test_quintic_step_derivatives_agree_with_finite_differences():
    """Velocity and acceleration are the time derivatives of the position."""
    args = (0.1, -0.4, 2.0, 0.8, 0.3, 0.5)
    h, t = 1e-6, 0.21
    p_minus = quintic_step(*args, t - h)
    p_plus = quintic_step(*args, t + h)
    _, v, a = quintic_step(*args, t)
    assert abs((p_plus[0] - p_minus[0]) / (2 * h) - v) < 1e-6
    assert abs((p_plus[1] - p_minus[1]) / (2 * h) - a) < 1e-5


def test_the_scalar_quintic_is_the_array_quintic_per_coordinate():
    """quintic_step_scalar (used by swing_step) gives quintic_step's state to rounding, also
    at and past the end of the horizon."""
    rng = np.random.default_rng(5)
    for _ in range(200):
        p0, v0, a0, p1, v1 = rng.normal(size=5)
        T, dt = rng.uniform(0.002, 0.5), rng.choice([1e-3, 0.01, 0.6])
        expected = [float(x) for x in quintic_step(p0, v0, a0, p1, v1, T, dt)]
        got = quintic_step_scalar(p0, v0, a0, p1, v1, T, dt)
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)


def test_receding_swing_reaches_a_fixed_aim_at_touchdown():
    """Stepping the receding swing every 1 ms lands the sole on the aim, clearance at mid-swing,
    never below the floor target."""
    params = RunningSwingParams(clearance=0.1, penetration=0.005)
    state = FootSwingState.at_rest([0.0, 0.1, 0.0], time=0.0)
    dt, t_td, aim = 1e-3, 0.5, np.array([0.9, 0.08, 0.0])
    heights = []
    t = 0.0
    while t < t_td - 1e-9:
        state = swing_step(state, t, dt, aim, t_td, 0.0, params)
        t += dt
        heights.append(state.position[2])
    np.testing.assert_allclose(state.position, [0.9, 0.08, -0.005], atol=1e-6)
    assert np.linalg.norm(state.velocity) < 1e-3
    assert abs(max(heights) - 0.1) < 0.005
    assert min(heights) >= -0.005 - 1e-12


def test_swing_with_arrival_lead_lands_that_much_earlier():
    """With an arrival lead the reference is on the aim, at rest, ``lead`` before the
    predicted touch-down, where without it the sole is still moving."""
    lead = 0.03
    dt, t_td, aim = 1e-3, 0.5, np.array([0.9, 0.08, 0.0])
    states = {}
    for name, params in (("lead", RunningSwingParams(arrival_lead=lead)),
                         ("none", RunningSwingParams())):
        state, t = FootSwingState.at_rest([0.0, 0.1, 0.0], time=0.0), 0.0
        while t < t_td - lead - 1e-9:
            state = swing_step(state, t, dt, aim, t_td, 0.0, params)
            t += dt
        states[name] = state
    np.testing.assert_allclose(states["lead"].position, [0.9, 0.08, -0.005], atol=1e-6)
    assert np.linalg.norm(states["lead"].velocity) < 1e-3
    assert np.linalg.norm(states["none"].velocity) > 0.01
    with pytest.raises(ConfigError, match="arrival_lead"):
        RunningSwingParams(arrival_lead=-0.01)


def test_swing_with_touchdown_speed_descends_onto_the_aim_and_keeps_descending():
    """With a touch-down speed the reference reaches the aim at the predicted touch-down
    descending at that speed, horizontally at rest, never below the floor target; stepped
    past the touch-down it stays on the floor target with that downward velocity."""
    speed = 0.5
    params = RunningSwingParams(clearance=0.1, penetration=0.005, touchdown_speed=speed)
    dt, t_td, aim = 1e-3, 0.5, np.array([0.9, 0.08, 0.0])
    state, t, heights = FootSwingState.at_rest([0.0, 0.1, 0.0], time=0.0), 0.0, []
    while t < t_td - 1e-9:
        state = swing_step(state, t, dt, aim, t_td, 0.0, params)
        t += dt
        heights.append(state.position[2])
    np.testing.assert_allclose(state.position, [0.9, 0.08, -0.005], atol=1e-5)
    np.testing.assert_allclose(state.velocity, [0.0, 0.0, -speed], atol=1e-4)
    assert min(heights) >= -0.005 - 1e-12
    assert abs(max(heights) - 0.1) < 0.005
    for _ in range(5):  # a late touch-down: the reference holds the floor, still descending
        state = swing_step(state, t, dt, aim, t_td, 0.0, params)
        t += dt
        assert state.position[2] == pytest.approx(-0.005)
        assert state.velocity[2] == pytest.approx(-speed)
    with pytest.raises(ConfigError, match="touchdown_speed"):
        RunningSwingParams(touchdown_speed=-0.1)


def test_swing_goal_is_frozen_before_touchdown():
    """Inside the freeze time a moved aim point no longer changes the goal."""
    params = RunningSwingParams(freeze_time=0.03)
    state = FootSwingState.at_rest([0.0, 0.0, 0.0])
    state = swing_step(state, 0.0, 1e-3, [0.5, 0.0], 0.3, 0.0, params)
    frozen = swing_step(state, 0.28, 1e-3, [0.7, 0.2], 0.3, 0.0, params)
    np.testing.assert_allclose(frozen.goal, state.goal)


def test_scaled_design_maps_toro_lengths_to_the_model():
    """Leg length and touch-down height are the ratio times the straight leg; the stride
    scales with them; the flight fraction and apex are the scaling's."""
    design = scaled_gait_design(0.95, GaitScaling(0.4, 0.9, 0.05))
    assert design.max_touchdown_leg_length == pytest.approx(0.855)
    assert design.nominal_touchdown_height == pytest.approx(0.855)
    assert design.max_stride == pytest.approx(TORO_GAIT.max_stride * 0.855 / 0.86)
    assert design.flight_fraction == 0.4 and design.nominal_apex_above_touchdown == 0.05


def test_gait_for_speed_rejects_bad_speeds():
    """A negative speed is a ConfigError, an unreachable speed an InfeasibleError naming
    the limit."""
    design = scaled_gait_design(0.95, GaitScaling())
    with pytest.raises(ConfigError, match="speed=-1.0"):
        running_gait_for_speed(design, -1.0)
    with pytest.raises(InfeasibleError, match="max_stride"):
        running_gait_for_speed(design, 50.0)
    gait = running_gait_for_speed(design, 2.0)
    assert gait.stance_time > 0 and gait.touchdown_height <= design.max_touchdown_leg_length


def test_gait_scaling_validates_fields():
    """Out-of-range scaling fields name themselves."""
    with pytest.raises(ConfigError, match="flight_fraction"):
        GaitScaling(flight_fraction=1.0)
    with pytest.raises(ConfigError, match="touchdown_leg_ratio"):
        GaitScaling(touchdown_leg_ratio=1.2)
