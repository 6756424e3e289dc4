"""Parts the whole-body experiments (stand, walk, run) share: the robot's plant in a new
builder, the optional disturbance observer, and the pelvis and soles over a state log."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.framework import DiagramBuilder

from loco_drake.robots.model import AddHumanoid


@dataclass
class WholeBodyDiagram:
    """What every built whole-body diagram holds: the ``Diagram``, its ``MultibodyPlant``
    and ``SceneGraph``, the robot's model instance and config, and the
    ``WholeBodyController``; each experiment's diagram adds its own parts."""

    diagram: object
    plant: object
    scene_graph: object
    robot_instance: object
    robot_config: object
    controller: object


def AddRobotPlant(simulation, robot):
    """A new ``DiagramBuilder`` with a ``MultibodyPlant`` (``simulation.plant``, Drake's
    ``MultibodyPlantConfig``) and ``SceneGraph`` holding the humanoid ``robot`` (not yet
    finalized).

    Returns:
        ``(builder, plant, scene_graph, robot_instance)``.
    """
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(simulation.plant, builder)
    return builder, plant, scene_graph, AddHumanoid(plant, robot)


def AddObserverIfEnabled(builder, scenario, plant, instance, mass: float, com_state,
                         estimate_input):
    """With ``scenario.observer.enabled``: the disturbance observer (5.68)–(5.76) on the
    measured contact force (known) and the CoM velocity, its estimate into
    ``estimate_input``; None otherwise. Gain ``scenario.observer.gain`` [1/s], period the
    controller's."""
    if not scenario.observer.enabled:
        return None
    from loco_drake.systems.disturbance_observer import AddMeasuredForceObserver

    return AddMeasuredForceObserver(builder, plant, instance, mass, scenario.observer.gain,
                                    scenario.simulation.controller_period,
                                    com_state.get_output_port(), estimate_input)


def pelvis_and_sole_positions(built, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pelvis origin (T, 3) and left, right sole frame origins (T, 2, 3) [m] in world over a
    state log (T, n) of ``built.robot_instance``, by forward kinematics."""
    plant, instance, robot = built.plant, built.robot_instance, built.robot_config
    context = plant.CreateDefaultContext()
    nq = plant.num_positions(instance)
    pelvis_body = plant.GetBodyByName(robot.pelvis_body, instance)
    frames = [plant.GetFrameByName(f, instance) for f in robot.sole_frames]
    pelvis = np.empty((len(state), 3))
    soles = np.empty((len(state), 2, 3))
    for i, x in enumerate(state):
        plant.SetPositions(context, instance, x[:nq])
        pelvis[i] = plant.EvalBodyPoseInWorld(context, pelvis_body).translation()
        for j, frame in enumerate(frames):
            soles[i, j] = frame.CalcPoseInWorld(context).translation()
    return pelvis, soles
