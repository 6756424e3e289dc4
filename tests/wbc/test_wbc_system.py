"""WholeBodyController LeafSystem: port contract, no direct feedthrough, discrete updates."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from loco_drake.errors import ConfigError
from loco_drake.systems.whole_body_controller import DIAGNOSTICS, WholeBodyController
from loco_drake.wbc.inputs import ControllerInputs


@pytest.fixture(scope="module")
def controller(robot):
    return WholeBodyController(robot, period=2e-3)


def test_ports_by_name(controller):
    """The documented input and output ports exist with the documented sizes."""
    m = controller.kernel.model
    sizes = {"plant_state": m.num_positions + m.num_velocities, "com_force_desired": 3,
             "angular_momentum_reference": 3, "contact_state": 2, "foot_references": 38,
             "torso_reference": 7}
    for name, size in sizes.items():
        assert controller.GetInputPort(name).size() == size
    outputs = {"actuation": m.num_actuators, "qp_status": 1, "foot_wrenches": 12,
               "solve_time": 1, "qp_diagnostics": len(DIAGNOSTICS)}
    for name, size in outputs.items():
        assert controller.GetOutputPort(name).size() == size


def test_no_direct_feedthrough(controller):
    """No output depends directly on any input (torques come from discrete state)."""
    for i in range(controller.num_input_ports()):
        for o in range(controller.num_output_ports()):
            assert not controller.HasDirectFeedthrough(i, o), (
                controller.get_input_port(i).get_name(), controller.get_output_port(o).get_name())


def test_discrete_update_holds_qp_torques(robot):
    """In a diagram with constant inputs (nominal standing state, weight as CoM force) the
    actuation output equals the kernel's QP torques, is held between updates, and the
    solve/failure counters in the Context count the periodic updates."""
    builder = DiagramBuilder()
    controller = builder.AddSystem(WholeBodyController(robot, period=0.01))
    m = controller.kernel.model
    x0 = np.concatenate((m.q_nominal, np.zeros(m.num_velocities)))
    weight = [0.0, 0.0, m.mass * m.gravity]
    for name, value in (("plant_state", x0), ("com_force_desired", weight),
                        ("contact_state", [1.0, 1.0])):
        source = builder.AddSystem(ConstantVectorSource(np.asarray(value, dtype=float)))
        builder.Connect(source.get_output_port(), controller.GetInputPort(name))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.Initialize()
    simulator.AdvanceTo(0.035)
    root = simulator.get_context()
    ctx = controller.GetMyContextFromRoot(root)
    tau = controller.GetOutputPort("actuation").Eval(ctx)
    expected = controller.kernel.compute(
        ControllerInputs(m.q_nominal, np.zeros(m.num_velocities), (1, 1), weight)).torques
    np.testing.assert_allclose(tau, expected, atol=1e-8)
    assert controller.GetOutputPort("qp_status").Eval(ctx)[0] == 1.0
    solves, failures = controller.counts(root)
    assert solves == 5 and failures == 0  # initialization + t = 0, 0.01, 0.02, 0.03
    wrench = controller.GetOutputPort("foot_wrenches").Eval(ctx)
    assert wrench[5] + wrench[11] == pytest.approx(weight[2], abs=1.0)


def test_bad_period_is_a_config_error(robot):
    """period <= 0 raises ConfigError naming it."""
    with pytest.raises(ConfigError, match="period"):
        WholeBodyController(robot, period=0.0)
