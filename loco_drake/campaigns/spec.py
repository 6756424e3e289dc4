"""The push campaign's typed spec: which experiment, which pushes, how they are searched.

A :class:`PushCampaignSpec` loads from YAML with
:func:`~loco_drake.experiments.config.load_config` (fields onto the defaults) or is built
from the command-line options; every invalid value is a
:class:`~loco_drake.errors.ConfigError` naming the field.

Push parameters of a case:

- **direction** [deg] in the ground plane, from +x (forward) towards +y (left): either
  ``directions`` = N angles evenly around the robot starting at +x (0, 360/N, ...), or the
  explicit list ``angles``;
- **magnitude** [N]: either the fixed list ``magnitudes`` (a grid), or ``bisection``: per
  (direction, phase, duration) the strongest survived push, searched with
  :func:`~loco_drake.experiments.search.bisect_boundary`'s rule (try ``low`` unless it is 0,
  double ``high`` while survived up to ``max_value``, then halve the bracket until it is
  narrower than ``tolerance``);
- **phase**, the push onset: for ``walk`` a fraction in [0, 1) of the step time into the
  mid-walk step (see :func:`~loco_drake.campaigns.cases.walk_onsets`); for ``stand``,
  which has no gait phase, the onset time [s] after the start of the simulation;
- **duration** [s] of the push (``durations``).

No ``from __future__ import annotations``: ``yaml_load_typed`` reads the field types.
"""

import dataclasses
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from loco_drake.errors import ConfigError
from loco_drake.experiments.config import check_duration, check_finite_number, check_types
from loco_drake.tools.validation import check_choice, check_nonnegative, check_positive

#: Experiments a push campaign can run.
CAMPAIGN_EXPERIMENTS = ("stand", "walk")
#: Directions of a spec that sets neither ``directions`` nor ``angles``.
DEFAULT_DIRECTIONS = 8


@dataclass
class BisectionSpec:
    """Per-direction search of the strongest survived push [N].

    Attributes:
        low: [N] a force expected to be survived, tried first unless it is 0 (a zero push
            is the unpushed run, taken as survived).
        high: [N] first upper guess (> low), doubled while survived.
        tolerance: [N] the search stops when the bracket is narrower (> 0).
        max_value: [N] doubling stops here (None: no bound).
    """

    low: float = 0.0
    high: float = 400.0
    tolerance: float = 10.0
    max_value: float | None = None

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_types(self, "bisection.")
        check_nonnegative("bisection.low", self.low)
        check_positive("bisection.high", self.high)
        check_positive("bisection.tolerance", self.tolerance)
        if not self.high > self.low:
            raise ConfigError(f"bisection.high={self.high!r} must be > "
                              f"bisection.low={self.low!r}")
        if self.max_value is not None:
            check_positive("bisection.max_value", self.max_value)
            if self.max_value < self.high:
                raise ConfigError(f"bisection.max_value={self.max_value!r} must be >= "
                                  f"bisection.high={self.high!r}")

    @property
    def check_low(self) -> bool:
        """``low`` is simulated first (it is > 0)."""
        return self.low > 0.0


@dataclass
class PushCampaignSpec:
    """A push campaign: every combination of direction, magnitude, phase and duration.

    Attributes:
        experiment: ``"stand"`` or ``"walk"``.
        scenario: the experiment's preset (None: its default preset).
        robot: bundled robot name or robot YAML path replacing the preset's (None: keep).
        directions: N push directions evenly around the robot from +x (None: the count
            :data:`DEFAULT_DIRECTIONS`, unless ``angles`` is set).
        angles: [deg] explicit push directions from +x towards +y (instead of
            ``directions``).
        magnitudes: [N] push forces of a grid campaign (instead of ``bisection``).
        bisection: the per-direction boundary search (instead of ``magnitudes``; with
            neither set, a bisection with the defaults of :class:`BisectionSpec`).
        phases: push onsets: ``walk``: fractions in [0, 1) of a step; ``stand``: times [s].
        durations: [s] push lengths.
        duration: [s] simulated time of each case (None: the preset's).
        max_retries: times a case is resubmitted after its worker died or it raised.
        settings: dotted fields of the experiment's config set in every case
            (``{"dcm.step_adjustment": False}`` for the expect-fall twin of a walking map);
            the push, robot and duration are the campaign's own and cannot be set here.
    """

    experiment: str = "stand"
    scenario: str | None = None
    robot: str | None = None
    directions: int | None = None
    angles: list[float] = field(default_factory=list)
    magnitudes: list[float] = field(default_factory=list)
    bisection: BisectionSpec | None = None
    phases: list[float] = field(default_factory=lambda: [0.5])
    durations: list[float] = field(default_factory=lambda: [0.1])
    duration: float | None = None
    max_retries: int = 1
    settings: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_campaign_fields(self, CAMPAIGN_EXPERIMENTS, reserved=PUSH_OWN_FIELDS)
        self._validate_directions()
        self._validate_magnitudes()
        self._validate_phases()
        _check_list("durations", self.durations, check_duration)

    def _validate_directions(self) -> None:
        if self.directions is not None and self.angles:
            raise ConfigError(f"directions={self.directions!r} and angles={self.angles!r} "
                              "exclude each other")
        if self.directions is not None and self.directions < 1:
            raise ConfigError(f"directions={self.directions!r} must be an integer >= 1")
        _check_list("angles", self.angles, check_finite_number, key=_angle_key, allow_empty=True)

    def _validate_magnitudes(self) -> None:
        if self.magnitudes and self.bisection is not None:
            raise ConfigError("magnitudes and bisection exclude each other (set one)")
        _check_list("magnitudes", self.magnitudes, check_nonnegative, allow_empty=True)
        if self.bisection is not None:
            self.bisection.validate()

    def _validate_phases(self) -> None:
        if self.experiment == "walk":
            _check_list("phases", self.phases, _check_step_fraction)
        else:
            _check_list("phases", self.phases, check_nonnegative)

    @property
    def mode(self) -> str:
        """``"grid"`` (``magnitudes`` set) or ``"bisection"``."""
        return "grid" if self.magnitudes else "bisection"

    @property
    def search(self) -> BisectionSpec:
        """The bisection of a ``"bisection"`` campaign (the defaults when not set)."""
        return self.bisection if self.bisection is not None else BisectionSpec()

    def angle_list(self) -> list[float]:
        """[deg] the push directions."""
        if self.angles:
            return [float(a) for a in self.angles]
        count = DEFAULT_DIRECTIONS if self.directions is None else self.directions
        return [360.0 * i / count for i in range(count)]


#: Fields of the experiment's config a push campaign sets in each case itself.
PUSH_OWN_FIELDS = ("push", "robot", "duration")
_SETTING_PATH = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")


def check_campaign_fields(spec, experiments, reserved=("robot", "duration")) -> None:
    """The fields every campaign spec has: types, ``experiment`` one of ``experiments``,
    ``scenario`` and ``robot`` not empty, ``duration`` a duration, ``max_retries`` >= 0
    and ``settings`` (:func:`check_settings`, none under ``reserved``).

    Raises:
        ConfigError: naming the first invalid field.
    """
    check_types(spec)
    check_choice("experiment", spec.experiment, experiments)
    for name in ("scenario", "robot"):
        if getattr(spec, name) is not None and not getattr(spec, name).strip():
            raise ConfigError(f"{name}={getattr(spec, name)!r} must not be empty")
    if spec.duration is not None:
        check_duration("duration", spec.duration)
    if spec.max_retries < 0:
        raise ConfigError(f"max_retries={spec.max_retries!r} must be >= 0")
    check_settings(spec.settings, reserved)


def check_settings(settings, reserved=(), name: str = "settings") -> None:
    """``settings`` maps dotted field paths (``"dcm.k_xi"``) to YAML scalars (bool, number,
    string, null) or lists of them; a path under one of the ``reserved`` fields is refused.

    Raises:
        ConfigError: naming ``settings.<path>`` and the value.
    """
    if not isinstance(settings, dict):
        raise ConfigError(f"{name}={settings!r} must be a mapping of dotted fields to values")
    for path, value in settings.items():
        if not isinstance(path, str) or not _SETTING_PATH.fullmatch(path):
            raise ConfigError(f"{name} key {path!r} must be a dotted field path (dcm.k_xi)")
        if path.split(".")[0] in reserved:
            raise ConfigError(f"{name}.{path}: {path.split('.')[0]!r} is set by the campaign "
                              f"itself (its own options), not by {name}")
        items = value if isinstance(value, list) else [value]
        for item in items:
            if item is not None and not isinstance(item, (bool, int, float, str)):
                raise ConfigError(f"{name}.{path}={value!r} must be a scalar or a list of "
                                  "scalars")
            if isinstance(item, float) and not math.isfinite(item):
                raise ConfigError(f"{name}.{path}={value!r} must be finite")


def parse_setting(option: str, text: str) -> tuple[str, object]:
    """``"dcm.k_xi=4"`` → ``("dcm.k_xi", 4)``: the value read as YAML (``false``, ``4``,
    ``0.5``, ``[1, 2]``, ``name``).

    Raises:
        ConfigError: no ``=``, or a value that is not YAML.
    """
    import yaml

    path, sep, value = text.partition("=")
    if not sep or not path.strip():
        raise ConfigError(f"{option} {text!r} must be FIELD=VALUE (dcm.step_adjustment=false)")
    try:
        return path.strip(), yaml.safe_load(value)
    except yaml.YAMLError:
        raise ConfigError(f"{option} {text!r}: {value!r} is not a YAML value") from None


def load_spec(schema, path):
    """Load the campaign spec ``schema`` from the YAML file ``path``
    (:func:`~loco_drake.experiments.config.load_config`); its free-form ``settings``
    mapping is read beside the typed fields and checked with :func:`check_settings`.

    Raises:
        ConfigError: naming the file, the field and the value.
    """
    import yaml

    from loco_drake.experiments.config import load_config, load_config_text

    try:
        document = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError):
        return load_config(schema, path)  # its message names the problem
    if not isinstance(document, dict) or "settings" not in document:
        return load_config(schema, path)
    settings = document.pop("settings")
    settings = {} if settings is None else settings
    spec = load_config_text(schema, yaml.safe_dump(document), str(path))
    try:
        return dataclasses.replace(spec, settings=settings)
    except ConfigError as exc:
        raise ConfigError(f"{schema.__name__} {str(path)!r}: {exc}") from exc


def _check_step_fraction(name: str, value) -> float:
    value = check_finite_number(name, value)
    if not 0.0 <= value < 1.0:
        raise ConfigError(f"{name}={value!r} must be a fraction of a step in [0, 1)")
    return value


def _angle_key(value: float) -> float:
    return round(math.fmod(math.fmod(value, 360.0) + 360.0, 360.0), 9) % 360.0


def _check_list(name: str, values: list, check, key=lambda v: round(float(v), 9),
                allow_empty: bool = False) -> None:
    """Each item passes ``check(name[i], value)``; the list is not empty (unless
    ``allow_empty``) and has no value twice (compared by ``key``: angles modulo 360)."""
    if not values and not allow_empty:
        raise ConfigError(f"{name}=[] must list at least one value")
    seen = {}
    for i, value in enumerate(values):
        check(f"{name}[{i}]", value)
        if key(value) in seen:
            raise ConfigError(f"{name}[{i}]={value!r} repeats {name}[{seen[key(value)]}]")
        seen[key(value)] = i
