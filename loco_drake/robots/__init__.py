"""Robot descriptions: model loading, foot geometry, limits, nominal posture."""

from loco_drake.robots.config import (
    RobotConfig,
    bundled_config_path,
    bundled_robot_names,
    load_robot_config,
)
from loco_drake.robots.model import (
    AddGround,
    AddHumanoid,
    actuated_joint_names,
    ground_friction_for,
    nominal_positions,
    torque_limits,
    validate_against_plant,
)

__all__ = [
    "AddGround",
    "AddHumanoid",
    "RobotConfig",
    "actuated_joint_names",
    "bundled_config_path",
    "bundled_robot_names",
    "ground_friction_for",
    "load_robot_config",
    "nominal_positions",
    "torque_limits",
    "validate_against_plant",
]
