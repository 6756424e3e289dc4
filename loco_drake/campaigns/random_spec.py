"""The Monte-Carlo campaign's typed spec: which experiment, how many samples, and the
distributions of the model and world errors.

A :class:`RandomCampaignSpec` loads from YAML with :func:`~.spec.load_spec` (fields onto the
defaults; ``settings`` free-form) or is built from the command-line options; every invalid
value is a :class:`~loco_drake.errors.ConfigError` naming the field. Example::

    experiment: walk
    scenario: flat
    samples: 100
    seed: 7
    settings: {footsteps.num_steps: 10}
    distributions:
      errors.mass_scale: {kind: uniform, low: 0.9, high: 1.1}
      errors.torso_com_offset: {kind: uniform, low: -0.02, high: 0.02}
      errors.controller_delay_steps: {kind: choice, values: [0, 1, 2]}
      errors.state_noise.velocity_std: {kind: uniform, low: 0.0, high: 0.02}

A distribution names a number field of the experiment's config by its dotted path; a list
field (``errors.torso_com_offset``) gets an independent draw per entry; an integer field
takes only integral draws (``choice``).

No ``from __future__ import annotations``: ``yaml_load_typed`` reads the field types.
"""

from dataclasses import dataclass, field

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.experiments.config import check_finite_number, check_types
from loco_drake.tools.validation import check_choice, check_nonnegative

#: Experiments whose config has the ``errors`` group a Monte-Carlo campaign varies.
RANDOM_EXPERIMENTS = ("walk",)
#: Kinds of :class:`Distribution`.
DISTRIBUTION_KINDS = ("uniform", "normal", "choice")
#: Most samples of one campaign.
MAX_SAMPLES = 100_000


@dataclass
class Distribution:
    """The distribution of one config field.

    Attributes:
        kind: ``"uniform"`` on [``low``, ``high``], ``"normal"`` N(``mean``, ``std``²) or
            ``"choice"``: one of ``values``, equally likely.
        low, high: bounds of ``uniform`` (low <= high).
        mean, std: of ``normal`` (std >= 0).
        values: the choices of ``choice`` (at least one).
    """

    kind: str = "uniform"
    low: float = 0.0
    high: float = 0.0
    mean: float = 0.0
    std: float = 0.0
    values: list[float] = field(default_factory=list)

    def validate(self, name: str = "distribution") -> None:
        """Raise :class:`ConfigError` naming ``name`` and the first invalid field."""
        check_types(self, f"{name}.")
        check_choice(f"{name}.kind", self.kind, DISTRIBUTION_KINDS)
        for attribute in ("low", "high", "mean", "std"):
            check_finite_number(f"{name}.{attribute}", getattr(self, attribute))
        for i, value in enumerate(self.values):
            check_finite_number(f"{name}.values[{i}]", value)
        if self.kind == "uniform" and not self.low <= self.high:
            raise ConfigError(f"{name}.low={self.low!r} must be <= {name}.high={self.high!r}")
        if self.kind == "normal":
            check_nonnegative(f"{name}.std", self.std)
        if self.kind == "choice" and not self.values:
            raise ConfigError(f"{name}.values=[] must list at least one value for a choice")

    def sample(self, rng: np.random.Generator, size: int | None = None):
        """One draw (``size`` None) or ``size`` independent draws from ``rng``."""
        if self.kind == "uniform":
            return rng.uniform(self.low, self.high, size)
        if self.kind == "normal":
            return rng.normal(self.mean, self.std, size)
        return rng.choice(np.asarray(self.values, dtype=float), size)

    @property
    def integral(self) -> bool:
        """Every draw is an integer (a ``choice`` of integers, or a point ``uniform``)."""
        if self.kind == "choice":
            return all(float(v).is_integer() for v in self.values)
        if self.kind == "uniform":
            return self.low == self.high and float(self.low).is_integer()
        return self.std == 0.0 and float(self.mean).is_integer()


@dataclass
class RandomCampaignSpec:
    """A Monte-Carlo campaign: ``samples`` runs of an experiment, each with its own draw of
    every distribution.

    Attributes:
        experiment: ``"walk"`` (an experiment with the ``errors`` group).
        scenario: the experiment's preset (None: its default preset).
        robot: bundled robot name or robot YAML path replacing the preset's (None: keep).
        duration: [s] simulated time of each case (None: the preset's).
        samples: runs (1 to 100 000).
        seed: the campaign's seed (integer >= 0): sample ``i`` draws from
            ``numpy.random.default_rng([seed, i])``, and its state noise (when the config
            has ``errors.state_noise``) is seeded from the sample's own seed.
        distributions: dotted field path of the experiment's config → its
            :class:`Distribution`.
        max_retries: times a case is resubmitted after its worker died or it raised.
        settings: dotted fields of the experiment's config set in every case (not one of
            the distributed ones).
    """

    experiment: str = "walk"
    scenario: str | None = None
    robot: str | None = None
    duration: float | None = None
    samples: int = 100
    seed: int = 0
    distributions: dict[str, Distribution] = field(default_factory=dict)
    max_retries: int = 1
    settings: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        from loco_drake.campaigns.spec import check_campaign_fields, check_settings

        check_campaign_fields(self, RANDOM_EXPERIMENTS)
        if not 1 <= self.samples <= MAX_SAMPLES:
            raise ConfigError(f"samples={self.samples!r} must be an integer in "
                              f"[1, {MAX_SAMPLES}]")
        if self.seed < 0:
            raise ConfigError(f"seed={self.seed!r} must be an integer >= 0")
        check_settings(dict.fromkeys(self.distributions, 0.0), ("robot", "duration"),
                       "distributions")
        for path, distribution in self.distributions.items():
            if not isinstance(distribution, Distribution):
                raise ConfigError(f"distributions.{path}={distribution!r} must be a "
                                  "Distribution (kind, low, high, mean, std, values)")
            distribution.validate(f"distributions.{path}")
        both = sorted(set(self.settings) & set(self.distributions))
        if both:
            raise ConfigError(f"settings.{both[0]} is also distributed (distributions."
                              f"{both[0]}); set it in one of them")


def field_value(config, path: str):
    """The value of the dotted field ``path`` of ``config``.

    Raises:
        ConfigError: ``path`` names no field.
    """
    import dataclasses

    value = config
    for key in path.split("."):
        if not dataclasses.is_dataclass(value) or key not in \
                {f.name for f in dataclasses.fields(value)}:
            raise ConfigError(f"distributions.{path}: {key!r} names no field of "
                              f"{type(value).__name__}")
        value = getattr(value, key)
    return value


def _optional_number(config, path: str) -> bool:
    """The dotted field ``path`` of ``config`` is annotated ``float | None``."""
    import typing

    *parents, name = path.split(".")
    owner = config
    for key in parents:
        owner = getattr(owner, key)
    kind = typing.get_type_hints(type(owner)).get(name)
    return set(typing.get_args(kind)) == {float, type(None)}


def has_field(config, path: str) -> bool:
    """``config`` has the dotted field ``path``."""
    try:
        field_value(config, path)
    except ConfigError:
        return False
    return True


def check_distributed_fields(spec: RandomCampaignSpec, config) -> dict[str, object]:
    """Path → the nominal value of every distributed field of ``config``: each must be a
    number, or a list of numbers (``int`` fields only with integral draws).

    Raises:
        ConfigError: naming ``distributions.<path>``.
    """
    if not spec.distributions:
        raise ConfigError("distributions={} must name at least one field to vary")
    nominal = {}
    for path, distribution in spec.distributions.items():
        value = field_value(config, path)
        if value is None and _optional_number(config, path):
            value = 0.0  # an optional number (None: the model's own value) takes draws
        items = value if isinstance(value, list) else [value]
        if not items or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                for v in items):
            raise ConfigError(f"distributions.{path}: the field holds {value!r}, not a "
                              "number or a list of numbers")
        if any(isinstance(v, int) for v in items) and not distribution.integral:
            raise ConfigError(f"distributions.{path}: the field is an integer; draw it "
                              "with kind: choice of integers")
        nominal[path] = value
    return nominal


def draw(spec: RandomCampaignSpec, nominal: dict, index: int) -> dict[str, object]:
    """Path → the value of sample ``index``: a number, or a list (one draw per entry) for
    a list field, integers for integer fields; from ``default_rng([spec.seed, index])``,
    the paths in sorted order."""
    rng = np.random.default_rng([spec.seed, index])
    values = {}
    for path in sorted(spec.distributions):
        distribution, value = spec.distributions[path], nominal[path]
        if isinstance(value, list):
            drawn = [float(v) for v in distribution.sample(rng, len(value))]
            values[path] = [int(v) if isinstance(n, int) else v for v, n in zip(drawn, value)]
        else:
            drawn = float(distribution.sample(rng))
            values[path] = int(drawn) if isinstance(value, int) else drawn
    return values


def parameter_columns(nominal: dict) -> list[str]:
    """The results columns of the drawn values: ``path`` for a number, ``path[i]`` for
    each entry of a list field (sorted by path)."""
    columns = []
    for path in sorted(nominal):
        value = nominal[path]
        columns += [f"{path}[{i}]" for i in range(len(value))] if isinstance(value, list) \
            else [path]
    return columns


def flat_parameters(values: dict) -> dict[str, float]:
    """The drawn ``values`` by :func:`parameter_columns` column."""
    flat = {}
    for path, value in values.items():
        if isinstance(value, list):
            flat.update({f"{path}[{i}]": float(v) for i, v in enumerate(value)})
        else:
            flat[path] = float(value)
    return flat

