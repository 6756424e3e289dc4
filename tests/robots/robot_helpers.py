"""Helpers shared by the robot-description tests (imported as a top-level module)."""

from pydrake.geometry import SceneGraph
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from loco_drake.robots.config import load_robot_config
from loco_drake.robots.model import AddGround, AddHumanoid

ROBOTS = ["loco_humanoid", "loco_humanoid_no_arms"]


def make_plant(name: str, ground: bool = True, time_step: float = 1e-3):
    """(plant, scene_graph, instance, config) for a bundled robot, finalized."""
    config = load_robot_config(name)
    plant = MultibodyPlant(time_step)
    scene_graph = SceneGraph()
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    instance = AddHumanoid(plant, config)
    if ground:
        AddGround(plant, config)
    plant.Finalize()
    return plant, scene_graph, instance, config


def strict_parse(path: str) -> tuple[MultibodyPlant, SceneGraph]:
    """Parse with Drake's strict parsing (warnings become errors); return the finalized plant
    and its scene graph (which must outlive the plant)."""
    plant = MultibodyPlant(1e-3)
    scene_graph = SceneGraph()
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    parser = Parser(plant)
    parser.SetStrictParsing()
    parser.AddModels(path)
    plant.Finalize()
    return plant, scene_graph
