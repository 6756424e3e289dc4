"""Running gait state machine and BID planner systems: transitions, port contracts, kernel."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from loco_drake.errors import ConfigError
from loco_drake.scenarios.pointmass_run import MakePointMassRunDiagram, make_scenario
from loco_drake.scenarios.running_targets import (
    JoystickReference,
    JoystickTargets,
    PreplannedTargets,
)
from loco_drake.systems.bid_planner import BidPlanner
from loco_drake.systems.bid_running import (
    BidPlannerParams,
    BidRunningController,
    periodic_takeoff_gains,
    stance_leg_force,
)
from loco_drake.systems.running_gait import (
    FLIGHT,
    STANCE,
    GaitState,
    RunningGaitStateMachine,
    running_gait_transition,
)

G = 9.81


def test_gait_touches_down_only_below_touchdown_height_and_descending():
    """Flight → stance needs z ≤ z_TD and ż < 0; the stance index and start time follow."""
    flight = GaitState(FLIGHT, 1.0, 3)
    assert running_gait_transition(flight, 1.2, 0.91, -1.0, 0.9, 0.25) == flight  # above
    assert running_gait_transition(flight, 1.2, 0.89, 0.5, 0.9, 0.25) == flight  # rising
    new = running_gait_transition(flight, 1.2, 0.9, -1.0, 0.9, 0.25)
    assert new == GaitState(STANCE, 1.2, 4) and new.stance_index == 3
    assert flight.stance_index == 3


def test_gait_takes_off_when_the_stance_time_is_over():
    """Stance → flight exactly at the tick that reaches T_s, not before."""
    stance = GaitState(STANCE, 2.0, 5)
    assert running_gait_transition(stance, 2.249, 0.5, 1.0, 0.9, 0.25) == stance
    assert running_gait_transition(stance, 2.25, 0.5, 1.0, 0.9, 0.25) == GaitState(FLIGHT, 2.25, 5)
    assert GaitState.from_vector(stance.vector()) == stance


def test_gait_system_stores_the_transition_of_each_tick():
    """Simulated with fixed inputs, the system's stored state follows the transition rule
    tick by tick; its output (the phase now) already shows a transition before the update,
    i.e. it has direct feedthrough from the inputs by design."""
    from pydrake.systems.analysis import Simulator

    gait = RunningGaitStateMachine(period=1e-3)
    simulator = Simulator(gait)
    context = simulator.get_mutable_context()
    com = gait.GetInputPort("com_state").FixValue(context, [0, 0, 0.85, 1.0, 0.0, -1.0])
    gait.GetInputPort("gait_timing").FixValue(context, [0.9, 0.25])
    out = GaitState.from_vector(gait.GetOutputPort("gait_state").Eval(context))
    assert out == GaitState(STANCE, 0.0, 1)
    assert gait.stored_state(context) == GaitState(FLIGHT, 0.0, 0)  # not yet updated
    assert gait.HasDirectFeedthrough(0, 0) and gait.HasDirectFeedthrough(1, 0)
    simulator.AdvanceTo(0.0105)
    assert gait.stored_state(context) == GaitState(STANCE, 0.0, 1)
    com.GetMutableData().set_value(np.array([0, 0, 1.0, 1.0, 0.0, 1.0]))
    simulator.AdvanceTo(0.2495)
    assert gait.stored_state(context).phase == STANCE
    simulator.AdvanceTo(0.2505)
    assert gait.stored_state(context) == GaitState(FLIGHT, 0.25, 1)


def test_planner_ports_have_no_direct_feedthrough():
    """Every BID planner output is computed from its stored plan (and the time), so no
    output depends directly on an input; the plant's state output neither."""
    built = MakePointMassRunDiagram(make_scenario("flat", duration=1.0))
    planner = built.planner
    names = [planner.get_output_port(i).get_name() for i in range(planner.num_output_ports())]
    assert {
        "leg_force_desired",
        "foot_positions",
        "contact",
        "aim_points",
        "phase",
        "diagnostics",
        "gait_timing",
    } <= set(names)
    for i in range(planner.num_input_ports()):
        for o in range(planner.num_output_ports()):
            assert not planner.HasDirectFeedthrough(i, o), (i, names[o])
    assert planner.GetOutputPort("leg_force_desired").size() == 6
    assert planner.GetOutputPort("foot_positions").size() == 6
    assert planner.GetOutputPort("contact").size() == 2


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


def test_periodic_terminal_velocity_is_the_gait_take_off_velocity():
    """With the periodic-gait terminal velocity ``(c_a + c_b) Δ`` for equal steps Δ, the
    touch-down state that the stance maps repeat (a fixed point, found from the affine
    one-stance map) is planned with the free foothold exactly on its target and every
    stance taking off with that same velocity: the terminal constraint does not bias the
    footholds of a periodic gait (it does with ``v = Δ / T_stride``)."""
    from loco_drake.running import plan_bid

    params, _ = _controller()
    c_a, c_b = periodic_takeoff_gains(params)
    d = 1.07
    v_term = (c_a + c_b) * d
    fall = np.sqrt(2 * G * (params.apex_height - params.touchdown_height))

    def plan(state, v):
        x, vx = state
        return plan_bid(
            [x, 0.0, params.touchdown_height],
            [vx, 0.0, -fall],
            "stance",
            0.0,
            [0.0] * 3,
            params.stance_time,
            params.apex_height,
            params.touchdown_height,
            [[0.0, 0.0], [d, 0.0], [2 * d, 0.0]],
            "velocity",
            terminal_velocity=[v, 0.0],
        )

    def one_stance(state, v):  # TD state of stance 1 relative to its target
        p = plan(state, v)
        return np.array([p.touchdown_states[1, 0, 0] - d, p.touchdown_states[1, 1, 0]])

    base = np.array([-0.2, 2.0])
    f0 = one_stance(base, v_term)
    jac = np.column_stack([one_stance(base + dv, v_term) - f0 for dv in np.eye(2)])
    fixed = np.linalg.solve(np.eye(2) - jac, f0 - jac @ base)
    p = plan(fixed, v_term)
    assert p.footholds[1, 0] == pytest.approx(d, abs=1e-9)
    np.testing.assert_allclose(p.takeoff_states[:, 1, 0], v_term, atol=1e-9)
    biased = plan(fixed, d / params.stride_time)  # the mean speed as terminal velocity
    assert abs(biased.footholds[1, 0] - d) > 1e-3


def test_targets_alternate_sides_and_preplanned_extrapolate():
    """Joystick targets lie half a step width left/right of the path at their instants;
    preplanned targets beyond the list repeat the last two-step stride."""
    ref = JoystickReference(speed_points=[(0.0, 2.0)], horizon=5.0)
    targets = JoystickTargets(ref, 0.2, first_side=1).footholds(0, [0.5, 1.0, 1.5])
    np.testing.assert_allclose(targets, [[1.0, 0.1, 0], [2.0, -0.1, 0], [3.0, 0.1, 0]], atol=1e-9)
    feet = np.array([[0, 0.1, 0], [1, -0.1, 0.05], [2, 0.1, 0.0], [3, -0.1, 0.1]])
    pre = PreplannedTargets(feet)
    np.testing.assert_allclose(pre.target(4), [4.0, 0.1, 0.0])
    np.testing.assert_allclose(pre.target(5), [5.0, -0.1, 0.1])
    assert pre.side(0) == 1 and pre.side(3) == -1


def test_bad_planner_parameters_raise():
    """Bad parameters raise ConfigError naming field and value."""
    with pytest.raises(ConfigError, match="terminal='halt'"):
        BidPlannerParams(terminal="halt")
    with pytest.raises(ConfigError, match="apex_height=0.91"):
        BidPlannerParams(apex_height=0.91)
    with pytest.raises(ConfigError, match="num_stances=1"):
        BidPlannerParams(num_stances=1)


def test_planner_builds_standalone():
    """The planner can be added to a builder on its own and exported."""
    builder = DiagramBuilder()
    params, ctrl = _controller()
    planner = builder.AddSystem(
        BidPlanner(params, ctrl.targets, np.r_[0, 0, 1.0, 2, 0, 0], np.zeros((2, 3)))
    )
    context = planner.CreateDefaultContext()
    np.testing.assert_array_equal(
        planner.GetOutputPort("leg_force_desired").Eval(context), np.zeros(6)
    )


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
