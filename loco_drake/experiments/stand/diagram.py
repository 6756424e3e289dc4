"""The standing-balance diagram.

``MakeStandDiagram(scenario)`` wires a discrete ``MultibodyPlant`` (SAP, lagged contact)
with the humanoid on flat ground, a DCM regulator towards the initial CoM (the walking
tracker (5.63) with constant references), the :class:`WholeBodyController` and a torso
push through the plant's ``applied_spatial_force`` input.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from loco_drake.experiments.stand.scenario import StandScenario
from loco_drake.experiments.whole_body import AddRobotPlant, WholeBodyDiagram
from loco_drake.robots.config import load_robot_config
from loco_drake.robots.model import AddGround, nominal_positions
from loco_drake.systems.dcm_standing_regulator import DcmStandingRegulator
from loco_drake.systems.torso_push import TorsoPush
from loco_drake.systems.whole_body_controller import AddWholeBodyController
from loco_drake.wbc.pipeline import resolve_pipelined


@dataclass
class StandDiagram(WholeBodyDiagram):
    """The built standing diagram and handles to its parts."""

    regulator: object
    push: object
    logs: dict
    visualizer: object
    q0: np.ndarray
    com_reference: np.ndarray


def MakeStandDiagram(scenario: StandScenario, meshcat=None) -> StandDiagram:
    """Build the standing diagram of ``scenario`` (Meshcat recording when given)."""
    scenario.validate()
    robot = load_robot_config(scenario.robot)
    builder, plant, scene_graph, instance = AddRobotPlant(scenario.simulation, robot)
    AddGround(plant, robot)
    if not scenario.sim_joint_limits:
        for index in plant.GetJointIndices(instance):
            joint = plant.get_joint(index)
            if joint.num_positions() == 1:
                joint.set_position_limits([-np.inf], [np.inf])
    plant.Finalize()
    q0 = nominal_positions(plant, robot, instance)
    plant.SetDefaultPositions(instance, q0)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, instance, q0)
    com_reference = plant.CalcCenterOfMassPositionInWorld(context, [instance])
    controller = AddWholeBodyController(builder, plant, instance, robot, scenario.wbc,
                                        scenario.simulation.controller_period,
                                        resolve_pipelined(scenario.pipelined_controller))
    regulator = builder.AddSystem(DcmStandingRegulator(plant, instance, com_reference,
                                                       scenario.k_xi))
    regulator.set_name("dcm_regulator")
    builder.Connect(plant.get_state_output_port(instance), regulator.get_input_port())
    builder.Connect(regulator.GetOutputPort("com_force_desired"),
                    controller.GetInputPort("com_force_desired"))
    contact = builder.AddSystem(ConstantVectorSource(np.ones(2)))
    contact.set_name("contact_state")
    builder.Connect(contact.get_output_port(), controller.GetInputPort("contact_state"))
    torso = plant.GetBodyByName(robot.torso_body, instance)
    push_config = scenario.push
    push = builder.AddSystem(TorsoPush(torso, push_config.vector, push_config.start,
                                       push_config.duration, (0.0, 0.0, push_config.height)))
    push.set_name("torso_push")
    builder.Connect(push.GetOutputPort("applied_spatial_force"),
                    plant.get_applied_spatial_force_input_port())
    visualizer = None
    if meshcat is not None:
        from loco_drake.systems.replay import AddReplayVisualizer, set_replay_camera

        visualizer = AddReplayVisualizer(builder, scene_graph, meshcat,
                                     scenario.simulation.visualization)
        set_replay_camera(meshcat, com_reference)
    period = scenario.log_period
    ports = {
        "state": plant.get_state_output_port(instance),
        "com_dcm": regulator.GetOutputPort("com_dcm"),
        "force_desired": regulator.GetOutputPort("com_force_desired"),
        "foot_wrenches": controller.GetOutputPort("foot_wrenches"),
        "actuation": controller.GetOutputPort("actuation"),
        "qp_diagnostics": controller.GetOutputPort("qp_diagnostics"),
        "qp_task_residuals": controller.GetOutputPort("qp_task_residuals"),
        "push": push.GetOutputPort("push_force"),
    }
    logs = {name: LogVectorOutput(port, builder, period) for name, port in ports.items()}
    diagram = builder.Build()
    diagram.set_name("stand")
    return StandDiagram(diagram, plant, scene_graph, instance, robot, controller, regulator,
                        push, logs, visualizer, q0, com_reference)
