"""Joint roles: the robot config says which joint is which; nothing outside the robot
descriptions names a joint of a bundled robot."""

import dataclasses
import pathlib

import pytest
from pydrake.multibody.plant import MultibodyPlant

from loco_drake.errors import ConfigError
from loco_drake.robots.config import (
    JOINT_ROLES,
    SIDE_JOINT_ROLES,
    bundled_robot_names,
    load_robot_config,
)
from loco_drake.robots.model import AddHumanoid

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _joint_names(robot) -> set[str]:
    plant = MultibodyPlant(0.0)
    instance = AddHumanoid(plant, robot)
    return {plant.get_joint(j).name() for j in plant.GetJointIndices(instance)}


@pytest.mark.parametrize("name", bundled_robot_names())
def test_bundled_robots_give_every_leg_role_a_joint_of_their_model(name):
    """Each bundled robot lists all 12 leg roles (and the arm roles when it has arms), each
    a joint of its model, no joint twice."""
    robot = load_robot_config(name)
    joints = _joint_names(robot)
    for side in ("left", "right"):
        for role in SIDE_JOINT_ROLES[:6]:
            assert robot.joint_for(f"{side}_{role}") in joints
    assert set(robot.joint_roles.values()) <= joints
    assert len(set(robot.joint_roles.values())) == len(robot.joint_roles)


@pytest.mark.parametrize("roles, named", [
    ({"left_kne": "left_knee"}, "'left_kne' is not a joint role; did you mean"),
    ({"left_knee": ""}, r"joint_roles\['left_knee'\]=''"),
    ({"left_knee": "a", "right_knee": "a"}, "joint 'a' has the roles"),
])
def test_invalid_joint_roles_are_named(roles, named):
    """A role that does not exist (with the close ones), an empty joint name and one joint
    with two roles are ConfigErrors naming them."""
    robot = load_robot_config("loco_humanoid")
    with pytest.raises(ConfigError, match=named):
        dataclasses.replace(robot, joint_roles=roles)


def test_a_role_naming_no_joint_of_the_model_is_named_when_loading():
    """A role whose joint the model does not have is named with the close candidates when
    the robot is added to a plant."""
    robot = load_robot_config("loco_humanoid")
    robot = dataclasses.replace(robot, joint_roles={**robot.joint_roles,
                                                    "left_knee": "left_kneee"})
    with pytest.raises(ConfigError, match=r"joint_roles\['left_knee'\]: unknown joint "
                                          r"'left_kneee'; close candidates"):
        _joint_names(robot)
    assert load_robot_config("loco_humanoid").joint_for("waist_roll") is None
    with pytest.raises(ConfigError, match="not a joint role"):
        robot.joint_for("tail")
    assert len(JOINT_ROLES) == len(set(JOINT_ROLES))


def test_no_joint_name_of_a_bundled_robot_outside_the_robot_descriptions():
    """No source outside ``loco_drake/robots`` and ``models`` names a joint of a bundled
    robot, whole or as a side-prefixed f-string (``{side}_knee``): they go through the
    robot's joint roles."""
    names = set().union(*(_joint_names(load_robot_config(n)) for n in bundled_robot_names()))
    suffixes = {name.split("_", 1)[1] for name in names if "_" in name}
    sources = [p for folder in ("loco_drake", "benchmarks", "notebooks")
               for p in (ROOT / folder).rglob("*") if p.suffix in (".py", ".ipynb", ".yaml")
               and "robots" not in p.relative_to(ROOT).parts]
    assert len(sources) > 50
    found = []
    for path in sources:
        text = path.read_text()
        found += [(path.name, n) for n in names if f"'{n}'" in text or f'"{n}"' in text
                  or f"{n}:" in text]
        found += [(path.name, s) for s in suffixes if f"}}_{s}" in text]
    assert not found
