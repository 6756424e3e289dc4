"""Property tests of the experiment config loaders: every preset round-trips through YAML,
valid changes load, and every invalid value is a ConfigError naming its field."""

import dataclasses
import math
import typing

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from property_helpers import PROPERTY
from pydrake.common.yaml import yaml_dump_typed

from loco_drake.errors import ConfigError
from loco_drake.experiments import experiment_names, get_experiment
from loco_drake.experiments.config import MAX_DURATION_S, load_config_text

#: Every experiment's config is loaded and validated per example: fewer examples.
SETTINGS = settings(PROPERTY, max_examples=25)


def _experiments():
    return [get_experiment(name) for name in experiment_names()]


def _number_fields(config, prefix=""):
    """Dotted paths of the float/int fields of ``config`` and its nested dataclasses."""
    hints = typing.get_type_hints(type(config))
    for f in dataclasses.fields(config):
        kind = hints[f.name]
        if dataclasses.is_dataclass(kind):
            yield from _number_fields(getattr(config, f.name), f"{prefix}{f.name}.")
        elif kind in (float, int):
            yield f"{prefix}{f.name}"


def _yaml_for(path: str, text: str) -> str:
    """YAML setting the dotted ``path`` to the YAML scalar/flow ``text``."""
    keys = path.split(".")
    lines = [f"{'  ' * i}{key}:" for i, key in enumerate(keys[:-1])]
    lines.append(f"{'  ' * (len(keys) - 1)}{keys[-1]}: {text}")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("experiment", _experiments(), ids=lambda e: e.name)
def test_every_preset_round_trips_through_yaml(experiment):
    """Each preset, written with Drake's ``yaml_dump_typed`` and loaded back, is the same
    config (the presets are complete, typed data; Drake's config types compare by their
    YAML)."""
    for preset in experiment.presets():
        text = yaml_dump_typed(experiment.make_config(preset))
        assert yaml_dump_typed(load_config_text(experiment.config_type, text)) == text


#: Values that no number field accepts: NaN, ±inf, a list, a mapping, a bool, null.
INVALID_YAML = (".nan", ".inf", "-.inf", "[1, 2]", "{a: 1}", "true", "null")
#: Fields for which +inf is a valid choice (an unbounded limit).
UNBOUNDED = {"max_force", "horizon"}


def _number_field_cases():
    return [(e, path) for e in _experiments()
            for path in sorted(_number_fields(e.config_type()))]


def _check_rejected(experiment, path: str, text: str) -> None:
    try:
        load_config_text(experiment.config_type, _yaml_for(path, text), "prop.yaml")
    except ConfigError as exc:
        assert path.split(".")[-1] in str(exc), (path, text, str(exc))
        assert "prop.yaml" in str(exc)
    else:
        pytest.fail(f"{path}: {text} was accepted")


@pytest.mark.parametrize("experiment, path", _number_field_cases(),
                         ids=lambda v: v if isinstance(v, str) else v.name)
def test_invalid_number_is_a_config_error_naming_the_field(experiment, path):
    """Every number field of every experiment's config, set to NaN, ±inf, a list, a
    mapping, a bool or null, raises ConfigError whose message names that field (and the
    file), and nothing else is raised."""
    for text in INVALID_YAML:
        if not (text == ".inf" and path.split(".")[-1] in UNBOUNDED):
            _check_rejected(experiment, path, text)


@pytest.mark.parametrize("experiment", _experiments(), ids=lambda e: e.name)
@SETTINGS
@given(data=st.data())
def test_a_string_for_a_number_is_named(experiment, data):
    """Any string where a number belongs raises ConfigError naming the field."""
    path = data.draw(st.sampled_from(sorted(_number_fields(experiment.config_type()))),
                     label="field")
    word = data.draw(st.text(alphabet="abcxyz", min_size=1, max_size=6), label="value")
    _check_rejected(experiment, path, repr(word))


@pytest.mark.parametrize("experiment", _experiments(), ids=lambda e: e.name)
@SETTINGS
@given(duration=st.floats(min_value=1e-3, max_value=MAX_DURATION_S))
def test_any_duration_up_to_the_maximum_loads(experiment, duration):
    """A duration in (0, MAX_DURATION_S] loads unchanged; beyond it is a named error."""
    config = load_config_text(experiment.config_type, f"duration: {duration!r}\n")
    assert config.duration == duration
    with pytest.raises(ConfigError, match="duration"):
        load_config_text(experiment.config_type,
                         f"duration: {MAX_DURATION_S * (1.0 + duration)!r}\n")
    assert math.isfinite(config.duration)
