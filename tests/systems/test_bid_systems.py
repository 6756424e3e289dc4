"""Running gait state machine and BID planner systems: stored transitions, port contracts."""

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from loco_drake.experiments import make_config
from loco_drake.experiments.pointmass_run.diagram import MakePointMassRunDiagram
from loco_drake.running.bid_params import BidPlannerParams
from loco_drake.running.gait_phase import FLIGHT, STANCE, GaitState
from loco_drake.running.joystick_targets import (
    JoystickReference,
    JoystickTargets,
    PreplannedTargets,
)
from loco_drake.systems.bid_planner import BidPlanner
from loco_drake.systems.running_gait import RunningGaitStateMachine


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
    built = MakePointMassRunDiagram(make_config("pointmass-run", "flat", duration=1.0))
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


def test_planner_builds_standalone():
    """The planner can be added to a builder on its own and exported."""
    builder = DiagramBuilder()
    targets = JoystickTargets(JoystickReference(speed_points=[(0.0, 2.0)], horizon=10.0), 0.2)
    planner = builder.AddSystem(
        BidPlanner(BidPlannerParams(terminal="periodic"), targets, np.r_[0, 0, 1.0, 2, 0, 0],
                   np.zeros((2, 3)))
    )
    context = planner.CreateDefaultContext()
    np.testing.assert_array_equal(
        planner.GetOutputPort("leg_force_desired").Eval(context), np.zeros(6)
    )
