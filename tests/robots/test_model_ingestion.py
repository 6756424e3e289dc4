"""Taking in a humanoid written as published models are (tests/robots/synthetic_robot.py):
each blocker of the old loader has its test, and the robot stands."""

import warnings

import numpy as np
import pytest
from pydrake.geometry import SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from synthetic_robot import write_published_robot

from loco_drake.errors import ConfigError
from loco_drake.robots.config import load_robot_config
from loco_drake.robots.model import (
    AddHumanoid,
    actuated_joint_names,
    torque_limits,
    validate_against_plant,
)


def _add(config):
    plant = MultibodyPlant(1e-3)
    scene_graph = SceneGraph()
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        instance = AddHumanoid(plant, config)
    plant.Finalize()
    return plant, scene_graph, instance, [str(w.message) for w in caught]


def test_a_published_model_loads_as_it_is(tmp_path):
    """package:// model found through package_paths, the fixed joint's <mimic> dropped
    with a note, the sole corners taken from the foot's collision box, sole frames added at
    their centre, every joint actuated with the URDF's efforts: the same joints and limits
    as the bundled robot the model was written from."""
    config = load_robot_config(write_published_robot(tmp_path))
    bundled = load_robot_config("loco_humanoid_no_arms")
    np.testing.assert_allclose(config.sole_corners_array, bundled.sole_corners_array)
    plant, _, instance, notes = _add(config)
    assert any("<mimic> on fixed joints dropped" in n and "'camera_joint'" in n
               for n in notes)
    assert any("sole corners of each foot" in n for n in notes)
    validate_against_plant(config, plant, instance)  # sole frames at the corners' centre
    reference, _, reference_instance, _ = _add(bundled)
    assert actuated_joint_names(plant, instance) == \
        actuated_joint_names(reference, reference_instance)
    np.testing.assert_allclose(torque_limits(plant, config, instance),
                               [plant.get_joint_actuator(i).effort_limit()
                                for i in plant.GetJointActuatorIndices()])


def test_sole_spheres_are_the_only_contact_at_the_corners(tmp_path):
    """contact: sole_spheres: each foot collides through one sphere per sole corner, its
    lowest point at the corner, with friction 1 (the ground's is chosen for it); nothing
    else of the robot collides (the STL mesh is gone)."""
    config = load_robot_config(write_published_robot(tmp_path))
    plant, scene_graph, instance, _ = _add(config)
    inspector = scene_graph.model_inspector()
    r = config.sole_sphere_radius
    for foot in config.foot_bodies:
        body = plant.GetBodyByName(foot, instance)
        ids = plant.GetCollisionGeometriesForBody(body)
        assert len(ids) == 4
        centres = sorted(tuple(inspector.GetPoseInFrame(g).translation().round(9))
                         for g in ids)
        expected = sorted(tuple((c + [0, 0, r]).round(9)) for c in config.sole_corners_array)
        assert centres == expected
        for g in ids:
            assert inspector.GetShape(g).radius() == pytest.approx(r)
            friction = inspector.GetProximityProperties(g).GetProperty("material",
                                                                       "coulomb_friction")
            assert friction.static_friction() == pytest.approx(1.0)
    others = [b for b in plant.GetBodyIndices(instance)
              if plant.get_body(b).name() not in config.foot_bodies]
    assert not any(plant.GetCollisionGeometriesForBody(plant.get_body(b)) for b in others)


def test_collision_meshes_drake_cannot_use_are_dropped_with_a_note(tmp_path):
    """contact: model keeps the model's geometry (the foot boxes) but drops the STL
    collision mesh Drake's contact cannot use, saying so."""
    config = load_robot_config(write_published_robot(tmp_path, contact="model"))
    plant, _, instance, notes = _add(config)
    assert any("collision meshes dropped" in n and "'torso: torso_collision.STL'" in n
               for n in notes)
    foot = plant.GetBodyByName("left_foot", instance)
    assert len(plant.GetCollisionGeometriesForBody(foot)) == 1


def test_a_model_without_transmissions_warns_of_its_passive_joints(tmp_path):
    """actuation: model on a model without transmissions: a warning naming the passive
    joints, and no actuators."""
    config = load_robot_config(write_published_robot(tmp_path, actuation="model"))
    plant, _, _, notes = _add(config)
    assert plant.num_actuators() == 0
    assert any("have no actuator and stay passive" in n and "'left_knee'" in n
               for n in notes)


@pytest.mark.parametrize("fields, named", [
    ({"model_file": "package://nowhere/robot.urdf"},
     "unknown package 'nowhere'; packages of package_paths: ['synthetic_humanoid']"),
    ({"package_paths": ["python:no-such-distribution"]},
     "'no-such-distribution' is not installed (pip install no-such-distribution)"),
    ({"package_paths": ["/no/such/folder"]}, "'/no/such/folder' is not a directory"),
    ({"sole_corners": [], "left_foot_body": "left_shank"},
     "the foot 'left_shank' has no axis-aligned collision box"),
    ({"contact": "everything"}, "contact='everything' must be one of"),
    ({"actuation": "some"}, "actuation='some' must be one of"),
])
def test_ingestion_problems_are_one_line_naming_the_element_and_the_fix(tmp_path, fields,
                                                                        named):
    """Each ingestion problem is one ConfigError line naming the file, the element and
    what to do."""
    with pytest.raises(ConfigError) as error:
        config = load_robot_config(write_published_robot(tmp_path, **fields))
        _add(config)
    message = str(error.value)
    assert named in message and "\n" not in message and "synthetic.yaml" in message


def test_a_misspelt_sole_frame_stays_an_error_without_add_sole_frames(tmp_path):
    """Without add_sole_frames a sole frame the model lacks is an unknown frame, not a
    frame silently added."""
    config = load_robot_config(write_published_robot(tmp_path, add_sole_frames=False))
    with pytest.raises(ConfigError, match="left_sole_frame: unknown frame 'left_sole'"):
        _add(config)


@pytest.mark.slow
def test_the_published_model_stands(tmp_path):
    """The synthetic published humanoid stands 2 s under the QP on its sole spheres: no
    fall, no QP failure, its CoM within 1 cm of the reference at the end (the feet do not
    sink)."""
    from loco_drake.experiments.base import run_experiment
    from loco_drake.experiments.registry import get_experiment

    stand = get_experiment("stand")
    config = stand.make_config("still", robot=str(write_published_robot(tmp_path)),
                               duration=2.0)
    metrics = run_experiment(stand, config, html=False, progress=False).metrics
    assert metrics["completed"] and not metrics["fell"]
    assert metrics["qp"]["failures"] == 0
    assert metrics["com_error_end_m"] < 0.01
