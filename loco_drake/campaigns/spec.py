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

import math
from dataclasses import dataclass, field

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

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_types(self)
        check_choice("experiment", self.experiment, CAMPAIGN_EXPERIMENTS)
        for name in ("scenario", "robot"):
            if getattr(self, name) is not None and not getattr(self, name).strip():
                raise ConfigError(f"{name}={getattr(self, name)!r} must not be empty")
        self._validate_directions()
        self._validate_magnitudes()
        self._validate_phases()
        _check_list("durations", self.durations, check_duration)
        if self.duration is not None:
            check_duration("duration", self.duration)
        if self.max_retries < 0:
            raise ConfigError(f"max_retries={self.max_retries!r} must be >= 0")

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
