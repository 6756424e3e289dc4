"""Typed robot configuration (``models/*.yaml``) and its loader.

A :class:`RobotConfig` names the parts of a humanoid model that the planners and the
whole-body controller need (feet, soles, torso, floating base), the nominal posture, the
torque limits and the contact friction.  It loads with Drake's
:func:`pydrake.common.yaml.yaml_load_typed`; :func:`load_robot_config` also accepts the name
of a bundled robot (``"loco_humanoid"``) and resolves the model file next to the YAML.

(No ``from __future__ import annotations`` here: ``yaml_load_typed`` reads the field types
at run time.)
"""

import collections.abc
import dataclasses
import difflib
import importlib.resources
import numbers
import os
import typing
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_load_data, yaml_load_typed

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array, check_positive, short_repr

#: Python package that holds the bundled models and their YAML configs.
MODELS_PACKAGE = "loco_drake.models"


def _default_sole_corners() -> list[list[float]]:
    """A 0.22 m x 0.10 m sole centred on the foot frame (front-left, front-right,
    back-left, back-right)."""
    return [[0.11, 0.05, 0.0], [0.11, -0.05, 0.0], [-0.11, 0.05, 0.0], [-0.11, -0.05, 0.0]]


#: [m] leg length of the bundled humanoid, the reference of :attr:`RobotConfig.length_scale`.
REFERENCE_LEG_LENGTH = 0.83

#: Joint roles per side.
SIDE_JOINT_ROLES = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll",
                    "shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow")
#: Every joint role a robot config may name in ``joint_roles``.
JOINT_ROLES = tuple(f"{side}_{role}" for side in ("left", "right")
                    for role in SIDE_JOINT_ROLES) + ("waist_yaw", "waist_pitch", "waist_roll")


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
        velocity_limits: [rad/s, m/s] joint name -> speed limit ``q̇_max`` (the joint's
            velocity limits become ``±q̇_max``); overrides the model's; the whole-body QP
            keeps joints below it (ACA rows (3.10)).
        friction: [-] Coulomb friction coefficient between the feet and the ground.
        leg_length: [m] hip pitch axis to ankle centre with the knee straight.
        package_paths: where ``package://`` URLs of ``model_file`` and of the model's
            meshes resolve: directories searched for ``package.xml``, or
            ``python:DISTRIBUTION`` (an installed Python distribution's package.xml files).
        contact: ``"model"`` (the model's collision geometry; meshes Drake cannot use for
            contact dropped) or ``"sole_spheres"`` (only spheres at the sole corners).
        sole_sphere_radius: [m] radius of the ``"sole_spheres"``.
        add_sole_frames: add ``left_sole_frame`` and ``right_sole_frame`` to a model that
            lacks them, at the centre of the sole corners with the foot's axes.
        actuation: ``"model"`` (its transmissions; passive joints are warned about) or
            ``"all_joints"`` (every joint with degrees of freedom actuated, efforts from
            ``torque_limits`` or the model).
        joint_roles: role -> joint name, for what needs a particular joint (the running
            metrics' arm swing and leg saturation): roles :data:`JOINT_ROLES`
            (``left_hip_pitch``, ``right_knee``, ``waist_yaw``, ...); a role not listed is
            absent (what needs it is left out, never guessed from names).
        source_dir: Directory for a relative ``model_file`` (set by the loader).
        source_file: The YAML file the config was loaded from (set by the loader; named in
            the error messages about the config).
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
    velocity_limits: dict[str, float] = field(default_factory=dict)
    friction: float = 0.8
    leg_length: float = 0.8
    joint_roles: dict[str, str] = field(default_factory=dict)
    package_paths: list[str] = field(default_factory=list)
    contact: str = "model"
    sole_sphere_radius: float = 0.01
    add_sole_frames: bool = False
    actuation: str = "model"
    source_dir: str = ""
    source_file: str = ""

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field.

        ``yaml_load_typed`` assigns fields after construction, so loaders call this again.
        """
        if not isinstance(self.name, str):
            raise ConfigError(f"name={short_repr(self.name)} must be a string")
        for name in ("model_file", "source_dir", "source_file"):
            value = getattr(self, name)
            if not isinstance(value, (str, os.PathLike)):
                raise ConfigError(f"{name}={short_repr(value)} must be a path (string)")
        for name in (
            "pelvis_body", "torso_body", "left_foot_body", "right_foot_body",
            "left_sole_frame", "right_sole_frame",
        ):
            value = getattr(self, name)
            if not isinstance(value, str) or not value:
                raise ConfigError(f"{name}={short_repr(value)} must be a non-empty string")
        if not (isinstance(self.sole_corners, list) and not self.sole_corners):
            self._validate_sole_corners()  # [] is derived by load_robot_config
        for joint, angle in _joint_map("nominal_posture", self.nominal_posture).items():
            key = f"nominal_posture[{joint!r}]"
            as_finite_array(key, _number(key, angle), ())
        for field_name in ("torque_limits", "velocity_limits"):
            for joint, limit in _joint_map(field_name, getattr(self, field_name)).items():
                key = f"{field_name}[{joint!r}]"
                check_positive(key, _number(key, limit))
        check_positive("friction", _number("friction", self.friction))
        check_positive("leg_length", _number("leg_length", self.leg_length))
        check_positive("sole_sphere_radius", _number("sole_sphere_radius",
                                                     self.sole_sphere_radius))
        if not isinstance(self.add_sole_frames, bool):
            raise ConfigError(f"add_sole_frames={short_repr(self.add_sole_frames)} must be "
                              "true or false")
        from loco_drake.robots.ingest import ACTUATION_MODES, CONTACT_MODES

        for name, choices in (("contact", CONTACT_MODES), ("actuation", ACTUATION_MODES)):
            if getattr(self, name) not in choices:
                raise ConfigError(f"{name}={short_repr(getattr(self, name))} must be one of "
                                  f"{list(choices)}")
        if not isinstance(self.package_paths, list) or not all(
                isinstance(p, str) and p for p in self.package_paths):
            raise ConfigError(f"package_paths={short_repr(self.package_paths)} must list "
                              "folders or python:DISTRIBUTION names")
        self._validate_joint_roles()

    def _validate_sole_corners(self) -> None:
        corners = _number_array("sole_corners", self.sole_corners)
        corners = as_finite_array("sole_corners", corners, (None, 3))
        if corners.shape[0] < 3:
            raise ConfigError(f"sole_corners has {corners.shape[0]} points; a sole needs >= 3")
        if np.linalg.matrix_rank(corners[:, :2] - corners[:, :2].mean(axis=0), tol=1e-6) < 2:
            raise ConfigError(
                f"sole_corners={short_repr(self.sole_corners)} span no area in the sole plane"
            )

    def _validate_joint_roles(self) -> None:
        roles = self.joint_roles
        if not isinstance(roles, collections.abc.Mapping):
            raise ConfigError(f"joint_roles={short_repr(roles)} must map roles to joint names")
        seen = {}
        for role, joint in roles.items():
            if role not in JOINT_ROLES:
                close = difflib.get_close_matches(str(role), JOINT_ROLES, n=3)
                hint = f"; did you mean {close}?" if close else f"; roles: {list(JOINT_ROLES)}"
                raise ConfigError(f"joint_roles: {short_repr(role)} is not a joint role{hint}")
            if not isinstance(joint, str) or not joint:
                raise ConfigError(f"joint_roles[{role!r}]={short_repr(joint)} must be a "
                                  "non-empty joint name")
            if joint in seen:
                raise ConfigError(f"joint_roles: joint {joint!r} has the roles "
                                  f"{seen[joint]!r} and {role!r}")
            seen[joint] = role

    @property
    def length_scale(self) -> float:
        """[-] ``leg_length`` over the bundled humanoid's (:data:`REFERENCE_LEG_LENGTH`):
        what robot-relative defaults (step length, clearance, fall height) are scaled by."""
        return float(self.leg_length) / REFERENCE_LEG_LENGTH

    def side_joint(self, side: str, role: str) -> str | None:
        """The joint of the per-side ``role`` (:data:`SIDE_JOINT_ROLES`) on ``side``
        (``"left"``, ``"right"``), None when not listed."""
        if side not in ("left", "right") or role not in SIDE_JOINT_ROLES:
            raise ConfigError(f"side={side!r}, role={role!r}: sides left, right; roles "
                              f"{list(SIDE_JOINT_ROLES)}")
        return self.joint_for(f"{side}_{role}")

    def joint_for(self, role: str) -> str | None:
        """The joint of ``role`` (one of :data:`JOINT_ROLES`), None when not listed."""
        if role not in JOINT_ROLES:
            raise ConfigError(f"{role!r} is not a joint role; roles: {list(JOINT_ROLES)}")
        return self.joint_roles.get(role)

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
    def where(self) -> str:
        """``"robot config '<file>': "`` for messages about a loaded config, else ``""``."""
        return f"robot config {str(self.source_file)!r}: " if self.source_file else ""

    @property
    def model_path(self) -> Path:
        """Absolute path of the model file (a ``package://`` URL resolved through
        ``package_paths``)."""
        from loco_drake.robots.ingest import model_location

        return model_location(self)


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
        ConfigError: unknown name; missing, unreadable or non-YAML file (a directory, a
            syntax error, not UTF-8); unknown key; a value of the wrong type or an invalid
            value.  The message is one line naming the file and, where known, the field and
            the offending value.
    """
    path = _config_path(path_or_name)
    where = f"robot config {str(path)!r}"
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"{where} is not UTF-8 text (byte {exc.object[exc.start]:#04x} at offset {exc.start})"
        ) from exc
    except OSError as exc:
        raise ConfigError(f"{where} cannot be read: {exc.strerror or exc}") from exc
    if not text.strip():  # (Drake would read ``filename=None`` for ``data=""``)
        raise ConfigError(f"{where}: the file is empty; expected a mapping of robot config fields")
    try:
        config = yaml_load_typed(schema=RobotConfig, data=text, allow_yaml_with_no_schema=False)
    except Exception as exc:  # Drake raises many types (and PyYAML its own): report them all
        raise ConfigError(f"{where}: {_yaml_problem(text, exc)}") from exc
    try:
        config.validate()
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from exc
    config = dataclasses.replace(
        config, source_dir=config.source_dir or str(path.resolve().parent),
        source_file=str(path.resolve()),
    )
    if not config.sole_corners:
        from loco_drake.robots.ingest import derive_sole_corners

        config = dataclasses.replace(config, sole_corners=derive_sole_corners(config))
    return config


# ----------------------------------------------------------------------------- helpers


def _config_path(path_or_name) -> Path:
    """The YAML file named by ``path_or_name`` (a path or a bundled robot name)."""
    if not isinstance(path_or_name, (str, os.PathLike)) or not str(path_or_name):
        raise ConfigError(
            f"robot={short_repr(path_or_name)} must be a YAML file or one of "
            f"{bundled_robot_names()}"
        )
    text = os.fspath(path_or_name)
    path = Path(text)
    try:
        if path.is_dir():
            if text in bundled_robot_names():  # e.g. an output folder named like the robot
                return bundled_config_path(text)
            raise ConfigError(f"robot config {text!r} is a directory, not a YAML file")
        if not (path.suffix in (".yaml", ".yml") or path.is_file()):
            path = bundled_config_path(text)
        if not path.is_file():
            raise ConfigError(f"robot config {text!r} does not exist")
    except OSError as exc:  # e.g. a parent directory that may not be searched
        raise ConfigError(f"robot config {text!r} cannot be accessed: {exc.strerror}") from exc
    return path


def _one_line(text: str, limit: int = 300) -> str:
    """``text`` with all whitespace runs (newlines included) collapsed to one space."""
    line = " ".join(str(text).split())
    return line if len(line) <= limit else line[: limit - 3] + "..."


def _yaml_problem(text: str, exc: Exception) -> str:
    """One line describing why ``yaml_load_typed`` rejected ``text`` (raising ``exc``).

    Drake's messages may span lines, lack the field (``float('abc')`` fails with Python's
    own message) or come from an unguarded attribute access, so the raw document is checked
    here against the dataclass fields to name the field and value; Drake's own message,
    made one line, is the fallback.
    """
    try:
        document = yaml_load_data(text, private=True)
    except Exception as parse_exc:  # noqa: BLE001 - PyYAML also raises ValueError (dates)
        return _yaml_syntax_problem(parse_exc)
    return _document_problem(document) or _one_line(f"{type(exc).__name__}: {exc}")


def _yaml_syntax_problem(exc: Exception) -> str:
    """``YAML syntax error at line L, column C: <problem>`` from a PyYAML ``MarkedYAMLError``."""
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    context = getattr(exc, "context", None)
    context_mark = getattr(exc, "context_mark", None)
    if context and context_mark is not None:
        problem += f" ({context} at line {context_mark.line + 1}, column {context_mark.column + 1})"
    elif context:
        problem += f" ({context})"
    kind = "YAML syntax error" if mark is not None else "invalid YAML"
    return _one_line(f"{kind}{where}: {problem}")


def _document_problem(document) -> str | None:
    """The first field of a raw YAML document that ``yaml_load_typed`` cannot load into a
    :class:`RobotConfig` (unknown key or wrong type), or None."""
    if document is None:
        return "the file is empty; expected a mapping of robot config fields"
    if not isinstance(document, collections.abc.Mapping):
        return (f"the document is a {type(document).__name__} ({short_repr(document)}); "
                "expected a mapping of robot config fields")
    schema = {f.name: f.type for f in dataclasses.fields(RobotConfig)}
    for key, value in document.items():
        if isinstance(key, str) and key.startswith("_"):
            continue  # private keys (anchors, templates) are dropped by Drake
        if key not in schema:
            close = difflib.get_close_matches(str(key), list(schema), n=3, cutoff=0.6)
            hint = f"close candidates: {close}" if close else f"known fields: {list(schema)}"
            return f"unknown field {short_repr(key)}; {hint}"
        problem = _value_problem(key, value, schema[key])
        if problem:
            return problem
    return None


def _value_problem(name: str, value, schema) -> str | None:
    """Why ``value`` (raw YAML) does not load as ``schema`` (Drake's conversion rules)."""
    origin, args = typing.get_origin(schema), typing.get_args(schema)
    if schema is str:
        return None if type(value) is str else f"{name}={short_repr(value)} must be a string"
    if schema is float:
        if type(value) in (int, float):
            return None
        if type(value) is str:
            try:
                float(value)
                return None
            except ValueError:
                pass
        return f"{name}={short_repr(value)} must be a number"
    if origin is list:
        if not isinstance(value, list):
            return f"{name}={short_repr(value)} must be a list"
        for i, item in enumerate(value):
            problem = _value_problem(f"{name}[{i}]", item, args[0])
            if problem:
                return problem
        return None
    if origin is dict:
        if not isinstance(value, collections.abc.Mapping):
            return f"{name}={short_repr(value)} must be a mapping of names to values"
        for key, item in value.items():
            if type(key) is not str:
                return f"{name} key {short_repr(key)} must be a string"
            problem = _value_problem(f"{name}[{key!r}]", item, args[1])
            if problem:
                return problem
        return None
    return None


def _number(name: str, value):
    """``value`` if it is a real number (not a bool or a string)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ConfigError(f"{name}={short_repr(value)} must be a number")
    return value


def _number_array(name: str, value) -> np.ndarray:
    """``value`` as an array if it holds only real numbers (no strings, bools or None)."""
    try:
        arr = np.asarray(value)
    except ValueError as exc:  # ragged nesting
        raise ConfigError(f"{name}={short_repr(value)} must be an N x 3 list of numbers") from exc
    if arr.dtype.kind not in "iuf":
        raise ConfigError(f"{name}={short_repr(value)} must be an N x 3 list of numbers")
    return arr


def _joint_map(name: str, value) -> collections.abc.Mapping:
    """``value`` if it maps non-empty joint names (strings) to anything."""
    if not isinstance(value, collections.abc.Mapping):
        raise ConfigError(
            f"{name}={short_repr(value)} must be a mapping of joint names to numbers"
        )
    for key in value:
        if not isinstance(key, str) or not key:
            raise ConfigError(
                f"{name} key {short_repr(key)} must be a non-empty joint name (string)"
            )
    return value
