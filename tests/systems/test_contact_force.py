"""The measured contact force: generalized base force against the sum over contact pairs."""

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from loco_drake.robots.config import load_robot_config
from loco_drake.robots.model import AddGround, AddHumanoid, nominal_positions
from loco_drake.systems.contact_force import AddContactForceSum, base_force_index


def test_base_force_equals_the_sum_over_contact_pairs():
    """The humanoid dropped onto the ground with zero torques: the floating base's
    generalized contact force equals the summed point-contact forces (to 1e-9 relative)
    at every sampled instant, and the robot's base force index is the base's v_WB."""
    robot = load_robot_config("loco_humanoid")
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=1e-3, discrete_contact_approximation="lagged"), builder)
    instance = AddHumanoid(plant, robot)
    AddGround(plant, robot)
    plant.Finalize()
    plant.SetDefaultPositions(instance, nominal_positions(plant, robot, instance))
    assert base_force_index(plant, instance) == 3
    torques = builder.AddSystem(ConstantVectorSource(np.zeros(plant.num_actuators(instance))))
    builder.Connect(torques.get_output_port(), plant.get_actuation_input_port(instance))
    from_base = AddContactForceSum(builder, plant, instance)
    from_pairs = AddContactForceSum(builder, plant)
    from_pairs.set_name("contact_force_pairs")
    assert from_base.uses_generalized_forces and not from_pairs.uses_generalized_forces
    simulator = Simulator(builder.Build())
    root = simulator.get_context()
    for t in (0.005, 0.02, 0.05):
        simulator.AdvanceTo(t)
        a, b = (s.get_output_port().Eval(s.GetMyContextFromRoot(root))
                for s in (from_base, from_pairs))
        assert b[2] > 10.0  # the feet touch the ground
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9 * np.linalg.norm(b))
