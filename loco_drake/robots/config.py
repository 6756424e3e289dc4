"""Typed robot configuration (``models/*.yaml``) and its loader.

A :class:`RobotConfig` names the parts of a humanoid model that the planners and the
whole-body controller need (feet, soles, torso, floating base), the nominal posture, the
torque limits and the contact friction.  It loads with Drake's
:func:`pydrake.common.yaml.yaml_load_typed`; :func:`load_robot_config` also accepts the name
of a bundled robot (``"loco_humanoid"``) and resolves the model file next to the YAML.

(No ``from __future__ import annotations`` here: ``yaml_load_typed`` reads the field types
at run time.)
"""

import dataclasses
import importlib.resources
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_load_typed

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array, check_positive

#: Python package that holds the bundled models and their YAML configs.
MODELS_PACKAGE = "loco_drake.models"


def _default_sole_corners() -> list[list[float]]:
    """A 0.22 m x 0.10 m sole centred on the foot frame (front-left, front-right,
    back-left, back-right)."""
    return [[0.11, 0.05, 0.0], [0.11, -0.05, 0.0], [-0.11, 0.05, 0.0], [-0.11, -0.05, 0.0]]


@dataclass
class RobotConfig:
    """Description of a humanoid for the locomotion controllers.

    Attributes:
        name: Robot name (informational; used in metrics).
        model_file: URDF/SDF file, absolute or relative to ``source_dir`` (the YAML's
            directory when loaded with :func:`load_robot_config`).
        pelvis_body: Floating-base body.
        torso_body: Upper-body link whose orientation the controller regulates.
        left_foot_body, right_foot_body: Foot links (frames at the ankle joint centres).
        left_sole_frame, right_sole_frame: Frames at the centre of each sole bottom, axes
            parallel to the foot frame.
        sole_corners: [m] N x 3 (N >= 3) contact points of the sole in the foot frame (same
            for both feet), e.g. the 4 corners where the foot collision spheres touch flat
            ground; the whole-body QP puts a friction pyramid at each.
        nominal_posture: [rad] joint name -> nominal angle; unlisted joints are 0.
        torque_limits: [N m] joint name -> torque limit; overrides the model's effort limit.
        friction: [-] Coulomb friction coefficient between the feet and the ground.
        leg_length: [m] hip pitch axis to ankle centre with the knee straight.
        source_dir: Directory for a relative ``model_file`` (set by the loader).
    """

    name: str = "robot"
    model_file: str = ""
    pelvis_body: str = "pelvis"
    torso_body: str = "torso"
    left_foot_body: str = "left_foot"
    right_foot_body: str = "right_foot"
    left_sole_frame: str = "left_sole"
    right_sole_frame: str = "right_sole"
    sole_corners: list[list[float]] = field(default_factory=_default_sole_corners)
    nominal_posture: dict[str, float] = field(default_factory=dict)
    torque_limits: dict[str, float] = field(default_factory=dict)
    friction: float = 0.8
    leg_length: float = 0.8
    source_dir: str = ""

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field.

        ``yaml_load_typed`` assigns fields after construction, so loaders call this again.
        """
        for name in (
            "pelvis_body", "torso_body", "left_foot_body", "right_foot_body",
            "left_sole_frame", "right_sole_frame",
        ):
            value = getattr(self, name)
            if not isinstance(value, str) or not value:
                raise ConfigError(f"{name}={value!r} must be a non-empty string")
        corners = as_finite_array("sole_corners", self.sole_corners, (None, 3))
        if corners.shape[0] < 3:
            raise ConfigError(f"sole_corners has {corners.shape[0]} points; a sole needs >= 3")
        spread = corners[:, :2] - corners[:, :2].mean(axis=0)
        if np.linalg.matrix_rank(spread, tol=1e-6) < 2:
            raise ConfigError(f"sole_corners={self.sole_corners!r} span no area in the sole plane")
        for joint, angle in self.nominal_posture.items():
            as_finite_array(f"nominal_posture[{joint!r}]", angle, ())
        for joint, limit in self.torque_limits.items():
            check_positive(f"torque_limits[{joint!r}]", limit)
        check_positive("friction", self.friction)
        check_positive("leg_length", self.leg_length)

    @property
    def sole_corners_array(self) -> np.ndarray:
        """[m] (4, 3) sole corner contact points in the foot frame."""
        return np.asarray(self.sole_corners, dtype=float)

    @property
    def sole_center(self) -> np.ndarray:
        """[m] (3,) centre of the sole bottom in the foot frame (mean of the corners)."""
        return self.sole_corners_array.mean(axis=0)

    @property
    def foot_bodies(self) -> tuple[str, str]:
        """(left, right) foot body names."""
        return (self.left_foot_body, self.right_foot_body)

    @property
    def sole_frames(self) -> tuple[str, str]:
        """(left, right) sole frame names."""
        return (self.left_sole_frame, self.right_sole_frame)

    @property
    def model_path(self) -> Path:
        """Absolute path of the model file."""
        if not self.model_file:
            raise ConfigError(f"model_file={self.model_file!r} must name a URDF/SDF file")
        path = Path(self.model_file)
        if not path.is_absolute():
            path = Path(self.source_dir or ".") / path
        return path.resolve()


def bundled_robot_names() -> list[str]:
    """Names of the robot configs shipped in ``loco_drake.models``."""
    root = importlib.resources.files(MODELS_PACKAGE)
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".yaml"))


def bundled_config_path(name: str) -> Path:
    """File-system path of the bundled config ``name`` (e.g. ``"loco_humanoid"``)."""
    resource = importlib.resources.files(MODELS_PACKAGE).joinpath(f"{name}.yaml")
    if not resource.is_file():
        raise ConfigError(f"robot={name!r} is not one of {bundled_robot_names()}")
    # Wheels install as plain directories, so the resource is already a real path.
    return Path(str(resource))


def load_robot_config(path_or_name: str | Path) -> RobotConfig:
    """Load a :class:`RobotConfig` from a YAML file or a bundled robot name.

    Args:
        path_or_name: A path to a YAML file, or the name of a bundled robot such as
            ``"loco_humanoid"`` (see :func:`bundled_robot_names`).

    Returns:
        The validated config; a relative ``model_file`` is resolved against the YAML's
        directory.

    Raises:
        ConfigError: unknown name, missing file, unknown YAML key or invalid value.
    """
    text = str(path_or_name)
    path = Path(text)
    if not (path.suffix in (".yaml", ".yml") or path.is_file()):
        path = bundled_config_path(text)
    if not path.is_file():
        raise ConfigError(f"robot config {text!r} does not exist")
    try:
        config = yaml_load_typed(
            schema=RobotConfig, filename=str(path), allow_yaml_with_no_schema=False
        )
    except (RuntimeError, KeyError, TypeError, AssertionError) as exc:
        raise ConfigError(f"robot config {str(path)!r}: {exc}") from exc
    if not config.source_dir:
        config = dataclasses.replace(config, source_dir=str(path.resolve().parent))
    config.validate()
    return config
