"""Per-tick BID running control: the frozen stance profile, the leg force, the parameters
and the re-anchored (leashed) reference."""

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.running.bid_controller import BidRunningController
from loco_drake.running.bid_params import BidPlannerParams
from loco_drake.running.gait_phase import FLIGHT, STANCE, GaitState
from loco_drake.running.joystick_targets import (
    JoystickReference,
    JoystickTargets,
    PreplannedTargets,
)
from loco_drake.running.run_memory import stance_leg_force

G = 9.81


def _controller(terminal="periodic"):
    params = BidPlannerParams(terminal=terminal)
    ref = JoystickReference(speed_points=[(0.0, 2.0)], horizon=10.0)
    return params, BidRunningController(params, JoystickTargets(ref, 0.2))


def test_kernel_freezes_the_stance_profile_and_force_is_leg_directed():
    """At touch-down the kernel freezes the profile (the stance foot is its mean force-line
    intersection, the previous aim point); later stance ticks keep it; the commanded force is
    the projection (6.46) of m(ẍ - g) onto the leg, zero at touch-down and take-off."""
    params, ctrl = _controller()
    com = np.array([0.0, 0.0, 1.0, 2.0, 0.0, 0.0])
    memory = ctrl.initial_memory(com, [[0, 0.1, 0], [0, -0.1, 0]])
    memory = ctrl.step(memory, 0.0, com, GaitState(FLIGHT, 0.0, 0))
    aim = memory.aim[0].copy()
    t_td = memory.plan.time_to_touchdown
    td = memory.plan.touchdown_states[0].ravel()
    memory = ctrl.step(memory, t_td, td, GaitState(STANCE, t_td, 1))
    np.testing.assert_allclose(memory.stance_foot[:2], aim[:2], atol=1e-12)
    frozen = memory.frozen.copy()
    assert memory.contact.tolist() == [1.0, 0.0]
    later = ctrl.step(
        memory,
        t_td + 0.1,
        np.concatenate([memory.plan.position(0.1), memory.plan.velocity(0.1)]),
        GaitState(STANCE, t_td, 1),
    )
    np.testing.assert_array_equal(later.frozen, frozen)
    for tau in (0.0, params.stance_time):
        np.testing.assert_allclose(stance_leg_force(later, t_td + tau, 50.0, True), 0.0, atol=1e-9)
    tau = 0.1
    force = stance_leg_force(later, t_td + tau, 50.0, True)
    raw = stance_leg_force(later, t_td + tau, 50.0, False)
    leg = later.stance_foot - later.plan.position(tau)
    assert np.linalg.norm(np.cross(force, leg)) < 1e-9 * np.linalg.norm(force)
    assert force @ raw == pytest.approx(force @ force, rel=1e-9)  # orthogonal projection
    assert raw[2] > 50.0 * G  # mid-stance the leg pushes up by more than the weight


def test_bad_planner_parameters_raise():
    """Bad parameters raise ConfigError naming field and value."""
    with pytest.raises(ConfigError, match="terminal='halt'"):
        BidPlannerParams(terminal="halt")
    with pytest.raises(ConfigError, match="apex_height=0.91"):
        BidPlannerParams(apex_height=0.91)
    with pytest.raises(ConfigError, match="num_stances=1"):
        BidPlannerParams(num_stances=1)


def test_leash_moves_the_reference_by_the_excess_deviation_only():
    """The re-anchored reference keeps the CoM within the leash of its nominal touch-down
    place (half a stance behind the foot on the reference); inside the leash it stays; the
    excess is measured in the heading frame; zero limits re-anchor on the CoM."""
    from loco_drake.running import leash_reference_offset

    r, v, ts = np.array([3.0, 0.2]), np.array([2.0, 0.0]), 0.2
    nominal = r - 0.5 * ts * v
    # inside the leash: unchanged
    o = leash_reference_offset([0.1, 0.0], nominal + [0.1 + 0.05, 0.02], r, v, 0.0, ts,
                               [0.1, 0.05])
    np.testing.assert_allclose(o, [0.1, 0.0])
    # 0.5 m behind (a backward push): the reference comes back by 0.4 m
    o = leash_reference_offset([0.0, 0.0], nominal - [0.5, 0.0], r, v, 0.0, ts, [0.1, 0.05])
    np.testing.assert_allclose(o, [-0.4, 0.0], atol=1e-12)
    # heading 90°: "along" is +y, so a 0.3 m deviation along y is cut to 0.1 m
    o = leash_reference_offset([0.0, 0.0], r + [0.0, 0.3], r, [0.0, 0.0], np.pi / 2, ts,
                               [0.1, 0.05])
    np.testing.assert_allclose(o, [0.0, 0.2], atol=1e-12)
    # zero limits: the nominal touch-down place is the measured CoM
    com = np.array([1.0, -0.4])
    o = leash_reference_offset([0.0, 0.0], com, r, v, 0.3, ts, [0.0, 0.0])
    np.testing.assert_allclose(r + o - 0.5 * ts * v, com, atol=1e-12)
    with pytest.raises(ConfigError, match="limits"):
        leash_reference_offset([0, 0], com, r, v, 0.0, ts, [-0.1, 0.0])


def test_kernel_reanchors_the_targets_at_touchdown():
    """With a leash the kernel re-anchors at a touch-down: a CoM far behind the
    reference pulls the next targets back to within the leash; without one the targets stay
    on the time-anchored reference. A leash needs a joystick target source."""
    ref = JoystickReference(speed_points=[(0.0, 2.0)], horizon=10.0)
    out = {}
    for leash in (None, (0.0, 0.0)):
        params = BidPlannerParams(terminal="periodic", reference_leash=leash)
        ctrl = BidRunningController(params, JoystickTargets(ref, 0.2))
        com = np.array([0.0, 0.0, 1.0, 2.0, 0.0, 0.0])
        memory = ctrl.initial_memory(com, [[0, 0.1, 0], [0, -0.1, 0]])
        memory = ctrl.step(memory, 0.0, com, GaitState(FLIGHT, 0.0, 0))
        t_td = memory.plan.time_to_touchdown
        td = memory.plan.touchdown_states[0].ravel().copy()
        td[0] -= 1.0  # a push set the robot 1 m back
        memory = ctrl.step(memory, t_td, td, GaitState(STANCE, t_td, 1))
        out[leash] = memory
    np.testing.assert_array_equal(out[None].reference_offset, [0.0, 0.0])
    x, y, vx, vy, _ = ref.pose_row(t_td)
    expected = td[:2] - (np.array([x, y]) - 0.5 * params.stance_time * np.array([vx, vy]))
    np.testing.assert_allclose(out[(0.0, 0.0)].reference_offset, expected, atol=1e-9)
    shift = out[(0.0, 0.0)].targets[1:, :2] - out[None].targets[1:, :2]
    assert np.all(shift[:, 0] < -0.5)  # the next targets came back with the robot
    with pytest.raises(ConfigError, match="reference_leash"):
        BidRunningController(BidPlannerParams(reference_leash=(0.1, 0.1)),
                             PreplannedTargets([[0, 0.1, 0], [1, -0.1, 0], [2, 0.1, 0]]))
    with pytest.raises(ConfigError, match="reference_leash"):
        BidPlannerParams(reference_leash=(0.1,))


def test_replanning_less_often_samples_the_same_plan_on_a_ballistic_flight():
    """With ``replan_period`` 20 ms the preview is solved every 20 ms and at the touch-down;
    the ticks in between keep the plan (the same object). On an exact ballistic flight the
    per-tick replanning of the thesis finds that same plan again (after its first tick,
    whose targets the first plan's timing still moves), so both give the same touch-down
    time, aim points, feet and, after the touch-down, the same frozen stance profile and
    leg force."""
    ref = JoystickReference(speed_points=[(0.0, 2.0)], horizon=10.0)
    every = BidRunningController(BidPlannerParams(), JoystickTargets(ref, 0.2))
    sparse = BidRunningController(BidPlannerParams(replan_period=0.02),
                                  JoystickTargets(ref, 0.2))
    x0, v0 = np.array([0.0, 0.0, 1.0]), np.array([2.0, 0.0, 0.5])
    soles = [[0, 0.1, 0], [0, -0.1, 0]]
    fast = every.initial_memory(np.concatenate([x0, v0]), soles)
    fast = every.step(fast, 0.0, np.concatenate([x0, v0]), GaitState(FLIGHT, 0.0, 0))
    slow = None  # from the plan of the second tick on
    solved_at = []
    t, dt = 1e-3, 1e-3
    while True:
        com = np.concatenate([x0 + v0 * t + 0.5 * np.array([0, 0, -G]) * t * t,
                              v0 + np.array([0, 0, -G]) * t])
        plan_before = None if slow is None else slow.plan
        fast = every.step(fast, t, com, GaitState(FLIGHT, 0.0, 0))
        slow = fast if slow is None else sparse.step(slow, t, com, GaitState(FLIGHT, 0.0, 0))
        if slow.plan is not plan_before:
            solved_at.append(round(t, 6))
        t_td = fast.plan_time + fast.plan.touchdown_times[0]
        assert slow.plan_time + slow.plan.touchdown_times[0] == pytest.approx(t_td, abs=1e-9)
        np.testing.assert_allclose(slow.aim, fast.aim, atol=1e-8)
        np.testing.assert_allclose(slow.feet, fast.feet, atol=1e-8)
        if t + dt > t_td:
            break
        t += dt
    assert solved_at == pytest.approx(np.arange(0.001, t + 1e-9, 0.02))
    td = fast.plan.touchdown_states[0].ravel()
    fast = every.step(fast, t_td, td, GaitState(STANCE, t_td, 1))
    slow = sparse.step(slow, t_td, td, GaitState(STANCE, t_td, 1))
    np.testing.assert_allclose(slow.frozen, fast.frozen, atol=1e-9)
    for tau in (0.03, 0.1):
        state = np.concatenate([fast.plan.position(tau), fast.plan.velocity(tau)])
        fast = every.step(fast, t_td + tau, state, GaitState(STANCE, t_td, 1))
        slow = sparse.step(slow, t_td + tau, state, GaitState(STANCE, t_td, 1))
        np.testing.assert_allclose(stance_leg_force(slow, t_td + tau, 50.0, True),
                                   stance_leg_force(fast, t_td + tau, 50.0, True), atol=1e-7)


def test_a_negative_replan_period_names_the_field():
    with pytest.raises(ConfigError, match="replan_period=-0.01"):
        BidPlannerParams(replan_period=-0.01)


def _ballistic(com, dt):
    """CoM state ``dt`` [s] of free flight after ``com``."""
    p, v = com[:3], com[3:]
    g = np.array([0.0, 0.0, -G])
    return np.concatenate([p + v * dt + 0.5 * g * dt * dt, v + g * dt])


@pytest.mark.parametrize("keep", [True, False])
def test_late_touchdown_keeps_the_flight_plans_stance_profile(keep):
    """``stance_from_flight_plan``: a touch-down detected ``δ`` after the instant the flight
    plan predicted keeps that plan's stance-0 profile with the predicted instant as its
    origin, so the profile starts at the ballistic touch-down state and at ``δ`` it is the
    measured (ballistic) state to O(δ²); without it a new profile starts at the detection
    from the later, lower state."""
    params = BidPlannerParams(terminal="periodic", stance_from_flight_plan=keep)
    ref = JoystickReference(speed_points=[(0.0, 2.0)], horizon=10.0)
    ctrl = BidRunningController(params, JoystickTargets(ref, 0.2))
    com = np.array([0.0, 0.0, 1.0, 2.0, 0.0, 0.0])
    memory = ctrl.initial_memory(com, [[0, 0.1, 0], [0, -0.1, 0]])
    memory = ctrl.step(memory, 0.0, com, GaitState(FLIGHT, 0.0, 0))
    flight_plan = memory.plan
    t_pred = flight_plan.time_to_touchdown
    delta = 0.0007  # detected at the next 1 ms tick
    measured = _ballistic(com, t_pred + delta)
    memory = ctrl.step(memory, t_pred + delta, measured, GaitState(STANCE, t_pred + delta, 1))
    if keep:
        np.testing.assert_array_equal(memory.frozen, flight_plan.coefficients[0])
        assert memory.touchdown_time == pytest.approx(t_pred, abs=1e-12)
        start = flight_plan.touchdown_states[0].ravel()
        np.testing.assert_allclose(np.concatenate([flight_plan.position(0.0),
                                                   flight_plan.velocity(0.0)]), start,
                                   atol=1e-9)
        # the profile meets the ballistic flight with zero force: their difference after
        # d grows like d² (velocity) and d³ (position)
        def gap(d):
            state = np.concatenate([flight_plan.position(d), flight_plan.velocity(d)])
            diff = state - _ballistic(com, t_pred + d)
            return np.linalg.norm(diff[:3]), np.linalg.norm(diff[3:])
        (p1, v1), (p2, v2) = gap(delta), gap(0.5 * delta)
        assert v1 < 1e-3 and p1 < 1e-6
        assert v1 / v2 == pytest.approx(4.0, rel=0.05)
        assert p1 / p2 == pytest.approx(8.0, rel=0.05)
    else:
        assert memory.touchdown_time == pytest.approx(t_pred + delta, abs=1e-12)
        np.testing.assert_allclose(memory.plan.position(0.0), measured[:3], atol=1e-9)
    # either way the leg force starts from zero and the contact is on
    assert memory.contact.tolist() == [1.0, 0.0]
    tau0 = memory.touchdown_time
    np.testing.assert_allclose(stance_leg_force(memory, tau0, 50.0, True), 0.0, atol=1e-9)


def test_joystick_heading_integrates_the_yaw_rate_and_matches_the_pose():
    """``heading_at`` is ``pose_row``'s heading column: θ0 + ∫ω on the grid, held at θ0
    before t = 0 and extrapolated with the final yaw rate beyond the horizon."""
    ref = JoystickReference(start_heading=0.3, speed_points=[(0.0, 1.0), (2.0, 3.0)],
                            yaw_rate_points=[(1.0, 0.5), (2.5, -0.2)], horizon=4.0)
    times = np.concatenate([[-0.5, 0.0], np.linspace(0.0, 4.0, 97), [4.0, 5.25]])
    for t in times:
        assert ref.heading_at(float(t)) == ref.pose_row(float(t))[4]
    expected = {0.5: 0.3, 2.0: 0.3 + 0.5, 3.0: 0.3 + 0.75 - 0.1, 5.25: 0.3 + 0.75 - 0.55}
    for t, heading in expected.items():
        assert ref.heading_at(t) == pytest.approx(heading, abs=2e-3)  # one grid cell
