"""Experiment configuration: the shared simulation part and typed YAML loading.

Every experiment's config is a dataclass composed of smaller typed configs; the simulation
part reuses Drake's ``MultibodyPlantConfig`` (time step, contact model and approximation).
Configs load from YAML with Drake's ``yaml_load_typed`` onto the defaults, so a file names
only what it changes; every error, a YAML syntax error, an unknown key, a value of the
wrong type or an invalid value, is a :class:`~loco_drake.errors.ConfigError` naming the
file, the field and the value.

No ``from __future__ import annotations``: ``yaml_load_typed`` reads the field types.
"""

import dataclasses
import math
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path

from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.visualization import VisualizationConfig

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import check_choice, check_positive

#: Discrete contact approximations of Drake's SAP/TAMSI solvers.
CONTACT_APPROXIMATIONS = ("lagged", "similar", "sap", "tamsi")
#: Longest simulated time a run accepts [s] (logs are kept in memory).
MAX_DURATION_S = 3600.0


def _plant_config() -> MultibodyPlantConfig:
    return MultibodyPlantConfig(time_step=1e-3, discrete_contact_approximation="lagged")


def _visualization_config() -> VisualizationConfig:
    from loco_drake.systems.replay import replay_visualization_config

    return replay_visualization_config()


@dataclass
class SimulationConfig:
    """How a whole-body experiment is simulated.

    Attributes:
        plant: Drake's plant config; ``time_step`` [s] > 0 (a discrete plant) and
            ``discrete_contact_approximation`` are the fields the experiments set.
        controller_period: [s] whole-body QP period (1e-3 = 1 kHz).
        visualization: Drake's visualization config of the Meshcat replay (and of
            ``--meshcat``): ``publish_period`` [s], ``default_illustration_color``,
            ``enable_alpha_sliders``, ``delete_on_initialization_event``; the replay draws
            the illustration geometry only.
    """

    plant: MultibodyPlantConfig = field(default_factory=_plant_config)
    controller_period: float = 1e-3
    visualization: VisualizationConfig = field(default_factory=_visualization_config)

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_positive("simulation.plant.time_step", self.plant.time_step)
        check_choice("simulation.plant.discrete_contact_approximation",
                     self.plant.discrete_contact_approximation, CONTACT_APPROXIMATIONS)
        check_positive("simulation.controller_period", self.controller_period)
        from loco_drake.systems.replay import check_replay_visualization

        check_replay_visualization(self.visualization, "simulation.visualization")


def check_duration(name: str, value, allow_zero: bool = False) -> float:
    """``value`` [s] as a float in (0, :data:`MAX_DURATION_S`] (or 0 with ``allow_zero``)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{name}={value!r} is not a number")
    if allow_zero and value == 0:
        return 0.0
    check_positive(name, value)
    if value > MAX_DURATION_S:
        raise ConfigError(f"{name}={value!r} exceeds the maximum of {MAX_DURATION_S:g} s")
    return float(value)


def check_finite_number(name: str, value) -> float:
    """``value`` as a float if it is a finite number (not a bool)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{name}={value!r} must be a finite number")
    return float(value)


def with_robot_fall_height(scenario, default: float, robot):
    """``scenario`` with its ``fall_height`` [m], if None, set to ``default`` times
    ``robot.length_scale`` (exactly ``default`` for the bundled robots); a given value
    stays."""
    if scenario.fall_height is not None:
        return scenario
    return dataclasses.replace(scenario, fall_height=default * robot.length_scale)


def check_types(config, prefix: str = "") -> None:
    """Raise :class:`ConfigError` unless every field of the dataclass ``config`` holds a
    value of its annotated type (numbers for ``float``, ``list`` for ``list[...]``,
    recursively for nested dataclasses); ``bool`` is not accepted as a number."""
    hints = typing.get_type_hints(type(config))
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        name = f"{prefix}{f.name}"
        kind = hints.get(f.name, f.type)
        if dataclasses.is_dataclass(kind):
            if not isinstance(value, kind):
                raise ConfigError(f"{name}={value!r} must be a {kind.__name__}")
            check_types(value, f"{name}.")
        elif not _has_type(value, kind):
            raise ConfigError(f"{name}={value!r} must be of type {_type_name(kind)}")


def _has_type(value, kind) -> bool:
    origin = typing.get_origin(kind)
    if kind is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if kind is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if kind in (bool, str):
        return isinstance(value, kind)
    if origin is list:
        (item,) = typing.get_args(kind) or (typing.Any,)
        return isinstance(value, list) and all(_has_type(v, item) for v in value)
    if origin in (typing.Union, types.UnionType):  # Optional[X] and X | None
        return any(_has_type(value, k) for k in typing.get_args(kind))
    if kind is type(None):
        return value is None
    return True  # Drake config types and anything else: checked by their own validate


def _type_name(kind) -> str:
    return getattr(kind, "__name__", None) or str(kind).replace("typing.", "")


def load_config(schema, path, defaults=None):
    """Load a ``schema`` dataclass from the YAML file ``path`` onto ``defaults`` (default:
    ``schema()``) with Drake's ``yaml_load_typed``, then check types and validate.

    Raises:
        ConfigError: the file is missing or unreadable, is not valid YAML, has an unknown
            key or a value of the wrong type, or a value its ``validate()`` rejects; the
            message names the file, the field and the value.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(f"{schema.__name__} file {str(path)!r}: "
                          f"{exc.strerror or type(exc).__name__}") from exc
    return load_config_text(schema, text, str(path), defaults)


def load_config_text(schema, text: str, source: str = "<yaml>", defaults=None):
    """:func:`load_config` of YAML ``text``; ``source`` names it in messages."""
    import yaml
    from pydrake.common.yaml import yaml_load_typed

    defaults = schema() if defaults is None else defaults
    where = f"{schema.__name__} {source!r}"
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{where}: invalid YAML: {_yaml_problem(exc)}") from exc
    if document is None:
        document = {}
    if not isinstance(document, dict):
        raise ConfigError(f"{where}: expected a mapping of fields, got {document!r}")
    try:
        config = yaml_load_typed(schema=schema, data=text, defaults=defaults)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from exc
    except Exception as exc:
        raise ConfigError(f"{where}: {_locate(schema, defaults, document, exc)}") from exc
    try:
        check_types(config)
        config.validate()
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from exc
    return config


def _locate(schema, defaults, document: dict, error: Exception, prefix: str = "") -> str:
    """Which field of ``document`` makes ``yaml_load_typed`` fail: each key is loaded alone
    (recursively into nested configs) until the failing one is found."""
    import yaml
    from pydrake.common.yaml import yaml_load_typed

    names = {f.name for f in dataclasses.fields(schema)}
    hints = typing.get_type_hints(schema)
    for key, value in document.items():
        if key not in names:
            return f"{prefix}{key}={value!r} is not a field (fields: {sorted(names)})"
        try:
            yaml_load_typed(schema=schema, data=yaml.safe_dump({key: value}), defaults=defaults)
        except Exception as exc:  # noqa: BLE001
            kind = hints.get(key)
            if dataclasses.is_dataclass(kind) and isinstance(value, dict):
                return _locate(kind, getattr(defaults, key), value, exc, f"{prefix}{key}.")
            if dataclasses.is_dataclass(kind):
                fields = sorted(f.name for f in dataclasses.fields(kind))
                return (f"{prefix}{key}={value!r} must be a mapping of {kind.__name__} fields "
                        f"{fields}")
            return f"{prefix}{key}={value!r}: {_one_line(exc)}"
    return _one_line(error)


def _yaml_problem(exc) -> str:
    """``line L, column C: problem`` of a YAML error (1-based)."""
    mark, problem = getattr(exc, "problem_mark", None), getattr(exc, "problem", None)
    if mark is None or problem is None:
        return _one_line(exc)
    return f"line {mark.line + 1}, column {mark.column + 1}: {problem}"


def _one_line(exc: Exception) -> str:
    text = " ".join(str(exc).split())
    return text if len(text) <= 300 else text[:297] + "..."


@dataclass
class PushConfig:
    """A constant push on a body of the robot for a while (world frame).

    Attributes:
        force: [N] magnitude (0: no push).
        direction: ``"x"``, ``"y"``, ``"-x"`` or ``"-y"``.
        start: [s] push start.
        duration: [s] push length.
        height: [m] point of the push above the body frame's origin.
        angle: [deg] direction in the ground plane, from +x towards +y (90: +y); when set
            it replaces ``direction``.
    """

    force: float = 0.0
    direction: str = "x"
    start: float = 1.0
    duration: float = 0.1
    height: float = 0.0
    angle: float | None = None

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        from loco_drake.systems.perturbations import PUSH_DIRECTIONS
        from loco_drake.tools.validation import check_nonnegative

        check_nonnegative("push.force", self.force)
        check_nonnegative("push.start", self.start)
        check_positive("push.duration", self.duration)
        check_finite_number("push.height", self.height)
        check_choice("push.direction", self.direction, PUSH_DIRECTIONS)
        if self.angle is not None:
            check_finite_number("push.angle", self.angle)

    @property
    def vector(self):
        """[N] the push force in world (3,): along ``angle`` when set, else ``direction``."""
        import numpy as np

        from loco_drake.systems.perturbations import PUSH_DIRECTIONS

        if self.angle is not None:
            angle = math.radians(self.angle)
            return self.force * np.array([math.cos(angle), math.sin(angle), 0.0])
        return self.force * np.asarray(PUSH_DIRECTIONS[self.direction], dtype=float)

    @property
    def end(self) -> float:
        """[s] push end."""
        return self.start + self.duration


def apply_settings(config, settings: dict):
    """``config`` with fields replaced, named by dotted paths into nested configs
    (``{"push.force": 200.0, "robot": "x.yaml"}``), type-checked and validated.

    Raises:
        ConfigError: a path that names no field, or an invalid value.
    """
    for path, value in settings.items():
        config = _replace_path(config, path.split("."), value, path)
    check_types(config)
    config.validate()
    return config


def _replace_path(config, keys: list, value, path: str):
    names = {f.name for f in dataclasses.fields(config)}
    if keys[0] not in names:
        raise ConfigError(f"{path!r} names no field of {type(config).__name__} "
                          f"(fields: {sorted(names)})")
    if len(keys) > 1:
        value = _replace_path(getattr(config, keys[0]), keys[1:], value, path)
    return dataclasses.replace(config, **{keys[0]: value})
