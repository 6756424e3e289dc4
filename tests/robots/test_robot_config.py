"""Tests of RobotConfig: YAML loading, validation, and validation against a plant."""

import dataclasses
import importlib.resources
import shutil
from pathlib import Path

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed
from pydrake.multibody.plant import MultibodyPlant
from robot_helpers import ROBOTS, make_plant

from loco_drake.errors import ConfigError
from loco_drake.robots.config import (
    RobotConfig,
    bundled_robot_names,
    load_robot_config,
)
from loco_drake.robots.model import (
    AddHumanoid,
    actuated_joint_names,
    ground_friction_for,
    torque_limits,
    validate_against_plant,
)


def test_bundled_names_and_resource_path():
    """Bundled configs are found through importlib.resources (as in an installed wheel),
    and their model file resolves next to the YAML."""
    assert set(ROBOTS) <= set(bundled_robot_names())
    resource = importlib.resources.files("loco_drake.models").joinpath("loco_humanoid.yaml")
    with importlib.resources.as_file(resource) as path:
        config = load_robot_config(path)
        assert config.model_path == (Path(path).parent / "loco_humanoid.urdf").resolve()
    assert config.model_path.is_file()
    assert load_robot_config("loco_humanoid") == config


def test_yaml_load_typed_path(tmp_path):
    """Drake's yaml_load_typed reads the bundled YAML into a RobotConfig with typed fields,
    and a copy in another directory resolves its model file relative to that directory."""
    source = load_robot_config("loco_humanoid")
    yaml_path = tmp_path / "copy.yaml"
    shutil.copy(source.model_path.with_suffix(".yaml"), yaml_path)
    raw = yaml_load_typed(schema=RobotConfig, filename=str(yaml_path))
    assert isinstance(raw.friction, float) and raw.friction == 0.8
    assert raw.nominal_posture["left_knee"] == 0.4
    assert raw.leg_length == pytest.approx(0.83)
    np.testing.assert_allclose(raw.sole_corners_array, source.sole_corners_array)
    copied = load_robot_config(yaml_path)
    assert copied.model_path == (tmp_path / "loco_humanoid.urdf").resolve()


def test_leg_length_matches_model():
    """leg_length equals the distance hip pitch axis to ankle centre at zero configuration."""
    plant, _, _, config = make_plant("loco_humanoid", ground=False)
    context = plant.CreateDefaultContext()
    hip = plant.GetBodyByName("left_thigh").EvalPoseInWorld(context).translation()
    ankle = plant.GetBodyByName("left_foot").EvalPoseInWorld(context).translation()
    assert np.linalg.norm(hip - ankle) == pytest.approx(config.leg_length, abs=1e-12)


@pytest.mark.parametrize(
    "changes, field",
    [
        ({"friction": 0.0}, "friction"),
        ({"friction": -0.3}, "friction"),
        ({"friction": float("nan")}, "friction"),
        ({"torque_limits": {"left_knee": 0.0}}, "torque_limits['left_knee']"),
        ({"torque_limits": {"left_knee": -5.0}}, "torque_limits['left_knee']"),
        ({"velocity_limits": {"left_knee": 0.0}}, "velocity_limits['left_knee']"),
        ({"velocity_limits": {"left_knee": float("nan")}}, "velocity_limits['left_knee']"),
        ({"leg_length": 0.0}, "leg_length"),
        ({"sole_corners": [[0.0, 0.0, 0.0]] * 3}, "sole_corners"),
        ({"nominal_posture": {"left_knee": float("inf")}}, "nominal_posture['left_knee']"),
        ({"torso_body": ""}, "torso_body"),
    ],
)
def test_invalid_values_raise(changes, field):
    """Non-positive friction/torque limits/leg length, non-finite numbers, a wrong corner
    shape and empty names raise ConfigError naming the field."""
    base = load_robot_config("loco_humanoid")
    with pytest.raises(ConfigError, match=field.replace("[", r"\[").replace("]", r"\]")):
        dataclasses.replace(base, **changes)


def test_invalid_value_in_yaml_raises(tmp_path):
    """A YAML file with friction <= 0 or an unknown key is rejected by the loader."""
    text = load_robot_config("loco_humanoid").model_path.with_suffix(".yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("friction: 0.8", "friction: -1.0"))
    with pytest.raises(ConfigError, match="friction=-1.0"):
        load_robot_config(bad)
    bad.write_text(text + "frction: 0.5\n")
    with pytest.raises(ConfigError, match="frction"):
        load_robot_config(bad)


def test_unknown_bundled_name_raises():
    """An unknown robot name raises ConfigError listing the bundled names."""
    with pytest.raises(ConfigError, match="loco_humanoid_no_arms"):
        load_robot_config("loco_humanoidd")


@pytest.mark.parametrize(
    "changes, bad",
    [
        ({"nominal_posture": {"left_kneee": 0.4}}, "left_kneee"),
        ({"torque_limits": {"right_elbw": 40.0}}, "right_elbw"),
        ({"left_sole_frame": "left_sol"}, "left_sol"),
        ({"torso_body": "torsoo"}, "torsoo"),
        ({"right_foot_body": "right_ft"}, "right_ft"),
    ],
)
def test_unknown_names_rejected_by_plant_validation(changes, bad):
    """validate_against_plant raises ConfigError naming the unknown joint/frame/body and
    suggesting close candidates."""
    plant, _, instance, config = make_plant("loco_humanoid", ground=False)
    validate_against_plant(config, plant, instance)  # the bundled config is consistent
    broken = dataclasses.replace(config, **changes)
    with pytest.raises(ConfigError, match=f"'{bad}'.*close candidates"):
        validate_against_plant(broken, plant, instance)


def test_sole_corners_must_match_sole_frame():
    """Sole corners whose centre is not at the sole frame are rejected."""
    plant, _, instance, config = make_plant("loco_humanoid", ground=False)
    shifted = (config.sole_corners_array + [0.01, 0.0, 0.0]).tolist()
    with pytest.raises(ConfigError, match="left_sole"):
        validate_against_plant(dataclasses.replace(config, sole_corners=shifted), plant, instance)


def test_torque_limits_in_actuator_order(robot):
    """torque_limits() lists the config limits in actuator order and the plant's actuator
    effort limits equal them (AddHumanoid applies the overrides)."""
    plant, _, instance, config = robot
    names = actuated_joint_names(plant, instance)
    limits = torque_limits(plant, config, instance)
    np.testing.assert_array_equal(limits, [config.torque_limits[n] for n in names])
    efforts = [
        plant.get_joint_actuator(i).effort_limit()
        for i in plant.GetJointActuatorIndices(instance)
    ]
    np.testing.assert_array_equal(limits, efforts)


def test_torque_limit_override_reaches_plant():
    """A torque limit in the config that differs from the URDF effort is applied."""
    config = load_robot_config("loco_humanoid_no_arms")
    config = dataclasses.replace(config, torque_limits={"left_knee": 123.0})
    plant = MultibodyPlant(1e-3)
    instance = AddHumanoid(plant, config)
    plant.Finalize()
    knee = plant.GetJointByName("left_knee").index()
    actuator = next(
        plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()
        if plant.get_joint_actuator(i).joint().index() == knee
    )
    assert actuator.effort_limit() == 123.0
    right_knee = actuated_joint_names(plant).index("right_knee")
    assert torque_limits(plant, config, instance)[right_knee] == 200.0


@pytest.mark.parametrize("mu", [0.3, 0.8, 1.0, 1.5])
def test_ground_friction_combination(mu):
    """The ground coefficient combined with the robot's by Drake's rule
    2 a b / (a + b) gives the configured friction; mu >= 2 is rejected."""
    mu_g = ground_friction_for(mu, 1.0)
    assert 2.0 * mu_g * 1.0 / (mu_g + 1.0) == pytest.approx(mu, rel=1e-12)
    with pytest.raises(ConfigError, match="friction=2.0"):
        ground_friction_for(2.0, 1.0)


def test_velocity_limits_set_the_joints_speed_limits_and_the_qp_reads_them():
    """``velocity_limits`` replaces a joint's velocity limits by ±q̇_max in the parsed
    model; the others keep the model's; an unknown or unactuated joint is named."""
    from pydrake.multibody.plant import MultibodyPlant

    from loco_drake.robots.model import AddHumanoid
    from loco_drake.wbc.model import ControllerModel

    config = dataclasses.replace(load_robot_config("loco_humanoid"),
                                 velocity_limits={"left_knee": 25.0})
    plant = MultibodyPlant(0.0)
    instance = AddHumanoid(plant, config)
    knee = plant.GetJointByName("left_knee", instance)
    assert knee.velocity_lower_limits()[0] == -25.0 and knee.velocity_upper_limits()[0] == 25.0
    assert plant.GetJointByName("right_knee", instance).velocity_upper_limits()[0] == 10.0
    model = ControllerModel(config)
    names = list(model.joint_names)
    assert model.v_max[names.index("left_knee")] == 25.0
    assert model.v_max[names.index("right_knee")] == 10.0
    with pytest.raises(ConfigError, match="velocity_limits.*left_kne"):
        AddHumanoid(MultibodyPlant(0.0), dataclasses.replace(
            config, velocity_limits={"left_kne": 5.0}))
