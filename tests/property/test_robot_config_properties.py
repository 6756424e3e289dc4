"""Property-based tests of the robot configuration: valid configs round-trip through YAML;
every invalid value, malformed YAML document or bad path raises ConfigError (one line,
naming the file and field), never another exception type."""

import dataclasses
import math
import shutil
import tempfile
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st
from property_helpers import (
    BAD_SCALARS,
    PROPERTY,
    assert_config_error,
    bad_arrays,
    finite,
)
from pydrake.common.yaml import yaml_dump_typed, yaml_load_data
from pydrake.multibody.plant import MultibodyPlant

from loco_drake.errors import ConfigError
from loco_drake.robots.config import RobotConfig, bundled_config_path, load_robot_config
from loco_drake.robots.model import AddHumanoid

BUNDLED = bundled_config_path("loco_humanoid")
BASE = load_robot_config("loco_humanoid")
JOINTS = sorted(BASE.torque_limits)
NAME_FIELDS = ("pelvis_body", "torso_body", "left_foot_body", "right_foot_body",
               "left_sole_frame", "right_sole_frame")


@st.composite
def valid_changes(draw) -> dict:
    """Random valid values for the numeric fields, the sole and the joint maps."""
    half_length, half_width = draw(finite(0.03, 0.2)), draw(finite(0.02, 0.1))
    cx, cz = draw(finite(-0.1, 0.1)), draw(finite(-0.1, 0.0))
    corners = [[cx + sx * half_length, sy * half_width, cz]
               for sx in (1, -1) for sy in (1, -1)]
    posture_joints = draw(st.lists(st.sampled_from(JOINTS), unique=True, max_size=6))
    limit_joints = draw(st.lists(st.sampled_from(JOINTS), unique=True, max_size=6))
    return {
        "name": draw(st.text("abcxyz_-0123456789", min_size=1, max_size=12)),
        "friction": draw(finite(0.05, 1.9)),
        "leg_length": draw(finite(0.2, 2.0)),
        "sole_corners": corners,
        "nominal_posture": {j: draw(finite(-1.0, 1.0)) for j in posture_joints},
        "torque_limits": {j: draw(finite(1.0, 500.0)) for j in limit_joints},
    }


def write_copy(directory: Path, text: str) -> Path:
    shutil.copy(BUNDLED.with_suffix(".urdf"), directory / "loco_humanoid.urdf")
    path = directory / "robot.yaml"
    path.write_text(text)
    return path


def load_or_config_error(path: Path):
    """Load ``path``: a RobotConfig, or the one-line message of the ConfigError raised
    (which must name the file); any other exception fails the test."""
    try:
        return load_robot_config(path)
    except ConfigError as exc:
        message = str(exc)
        assert "\n" not in message, message
        assert str(path) in message, message
        return message


@settings(PROPERTY, max_examples=40)
@given(valid_changes())
def test_valid_config_round_trips_through_yaml(changes):
    """A valid RobotConfig dumped with Drake's yaml_dump_typed loads back equal (fields
    typed, model file resolved next to the YAML), and AddHumanoid accepts it."""
    config = dataclasses.replace(BASE, **changes, source_dir="", source_file="")
    text = yaml_dump_typed(dataclasses.replace(config, model_file="loco_humanoid.urdf"))
    with tempfile.TemporaryDirectory() as folder:
        path = write_copy(Path(folder), text)
        loaded = load_robot_config(path)
        assert loaded.source_file == str(path.resolve())
        assert loaded.model_path == (Path(folder) / "loco_humanoid.urdf").resolve()
        expected = dataclasses.replace(config, model_file="loco_humanoid.urdf",
                                       source_dir=loaded.source_dir,
                                       source_file=loaded.source_file)
        assert loaded == expected
        AddHumanoid(MultibodyPlant(0.0), loaded)


def bad_value(field: str, data):
    """A random invalid value for RobotConfig field ``field``."""
    if field in NAME_FIELDS:
        return data.draw(st.sampled_from(["", None, 3, ["pelvis"], b"pelvis"]))
    if field == "name":
        return data.draw(st.sampled_from([None, 3, ["robot"], {"a": 1}]))
    if field == "model_file":
        return data.draw(st.sampled_from([None, 3, ["x.urdf"], 1.5]))
    if field == "sole_corners":
        return data.draw(st.one_of(
            bad_arrays((4, 3)),
            st.just([[0.1, 0.0, 0.0]] * 2), st.just([[0.0, 0.0, 0.0], [0.1, 0.1, 0.0],
                                                     [0.2, 0.2, 0.0]]),
            st.just([[0.1, "front", 0.0]] * 4), st.just([[True, False, True]] * 4)))
    if field in ("nominal_posture", "torque_limits"):
        joint = data.draw(st.sampled_from(JOINTS))
        value = data.draw(st.one_of(BAD_SCALARS, st.sampled_from(["0.3", True]),
                                    finite(-10.0, 0.0) if field == "torque_limits"
                                    else st.just(math.nan)))
        return data.draw(st.sampled_from([
            {joint: value}, None, [joint], "left_knee: 0.3", {3: 0.1}, {"": 0.1}]))
    if field == "add_sole_frames":
        return data.draw(st.sampled_from([math.nan, 1, 0, 0.0, "true", None, [True]]))
    if field in ("contact", "actuation"):
        return data.draw(st.sampled_from(["", "Model", None, 3, True, ["model"]]))
    return data.draw(st.one_of(BAD_SCALARS, finite(-5.0, 0.0), st.sampled_from(["0.8", True])))


def model_names() -> set:
    """Names of every body, frame and joint of the bundled humanoid (parsed once)."""
    if not _MODEL_NAMES:
        plant = MultibodyPlant(0.0)
        instance = AddHumanoid(plant, BASE)
        for getter, indices in ((plant.get_body, plant.GetBodyIndices(instance)),
                                (plant.get_frame, plant.GetFrameIndices(instance)),
                                (plant.get_joint, plant.GetJointIndices(instance))):
            _MODEL_NAMES.update(getter(i).name() for i in indices)
    return _MODEL_NAMES


_MODEL_NAMES: set = set()

FIELDS = [f.name for f in dataclasses.fields(RobotConfig) if f.name not in
          ("source_dir", "source_file")]


@settings(PROPERTY, max_examples=120)
@given(st.sampled_from(FIELDS), st.data())
def test_invalid_field_raises_config_error(field, data):
    """RobotConfig (and dataclasses.replace of a loaded config) rejects a wrong type,
    NaN/inf, a non-positive number, a numeric string or bool, an empty name, a bad joint
    map or a degenerate sole with a ConfigError naming the field."""
    bad = bad_value(field, data)
    assert_config_error(RobotConfig, field, **{field: bad})
    assert_config_error(dataclasses.replace, field, BASE, **{field: bad})


YAML_FIELDS = [f for f in FIELDS if f != "model_file"]
YAML_VALUES = st.one_of(
    st.sampled_from([
        "[", "]", "{", "{a: 1}", "[1, 2", "'unterminated", '"bad \\q escape"', "~", "yes",
        "no", "1e999", "-.inf", ".nan", "!!binary AAAA", "!!int x", "*missing", "&a",
        "[[1, 2, 3]]", "[[a, b, c], [1, 2, 3], [4, 5, 6]]", "{x: [1, 2]}", "2024-13-01",
        "0x1G", "- a", "@", "`", "%TAG", "| \n  text", "{? [1, 2]: 3}", "!!python/none ''",
    ]),
    st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), max_size=20),
)


@settings(PROPERTY, max_examples=150)
@given(st.sampled_from(YAML_FIELDS), YAML_VALUES)
def test_any_value_in_the_yaml_loads_or_is_a_config_error(field, value):
    """Whatever text stands as a field's value in the robot YAML, loading either succeeds
    or raises a one-line ConfigError naming the file, never another exception; when the
    document still parses into the same keys, the message names the field."""
    lines = BUNDLED.read_text().splitlines()
    start = next((i for i, line in enumerate(lines) if line.startswith(f"{field}:")),
                 len(lines))  # a field the bundled YAML leaves out is appended
    stop = start + 1
    while stop < len(lines) and lines[stop].startswith(("  ", "#")):
        stop += 1
    text = "\n".join(lines[:start] + [f"{field}: {value}"] + lines[stop:]) + "\n"
    keys = list(yaml_load_data(BUNDLED.read_text()))
    keys += [] if field in keys else [field]
    with tempfile.TemporaryDirectory() as folder:
        outcome = load_or_config_error(write_copy(Path(folder), text))
    if isinstance(outcome, RobotConfig):
        return
    try:
        document = yaml_load_data(text)
    except Exception:  # noqa: BLE001 - a syntax error: the message need not name a field
        return
    if isinstance(document, dict) and list(document) == keys and "YAML" not in outcome:
        assert field in outcome, outcome


YAML_DATA = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-10, 10), finite(-1e3, 1e3),
              st.text("abc xyz:-[]{}", max_size=6)),
    lambda inner: st.one_of(st.lists(inner, max_size=3),
                            st.dictionaries(st.sampled_from(FIELDS + ["frction", "x"]), inner,
                                            max_size=4)),
    max_leaves=8,
)


@settings(PROPERTY, max_examples=100)
@given(st.one_of(YAML_DATA, st.dictionaries(st.sampled_from(YAML_FIELDS), YAML_DATA,
                                            min_size=1, max_size=4)))
def test_any_yaml_document_loads_or_is_a_config_error(document):
    """Any YAML document (scalars, lists, maps with known or unknown keys) loads or raises
    a one-line ConfigError naming the file, never another exception type."""
    import yaml

    text = yaml.safe_dump(document)
    with tempfile.TemporaryDirectory() as folder:
        load_or_config_error(write_copy(Path(folder), text))


@settings(PROPERTY, max_examples=60)
@given(st.binary(max_size=40))
def test_any_bytes_load_or_are_a_config_error(raw):
    """Arbitrary bytes in the robot file (not UTF-8, control characters, BOMs) load or
    raise a one-line ConfigError naming the file."""
    with tempfile.TemporaryDirectory() as folder:
        path = write_copy(Path(folder), "")
        path.write_bytes(raw)
        load_or_config_error(path)


@settings(PROPERTY, max_examples=60)
@given(st.one_of(st.text(max_size=20), st.sampled_from([
    None, 3, 2.5, b"loco_humanoid", ["loco_humanoid"], "", ".", "/", "nope.yaml", "x.yml"])))
def test_any_path_argument_loads_or_is_a_config_error(value):
    """Any argument to load_robot_config (random text, NUL bytes, directories, missing
    files, wrong types) gives a config or a ConfigError, never another exception."""
    try:
        config = load_robot_config(value)
    except ConfigError as exc:
        assert "\n" not in str(exc)
    else:
        assert config.source_file


@settings(PROPERTY, max_examples=40)
@given(st.sampled_from(NAME_FIELDS + ("nominal_posture", "torque_limits")),
       st.text(st.characters(codec="ascii", categories=("L", "N", "P")), min_size=1,
               max_size=16))
def test_unknown_names_are_rejected_when_the_model_is_added(field, name):
    """A body, frame or joint name the model lacks makes AddHumanoid raise a ConfigError
    naming the field and the name (with candidates), before the plant is finalized."""
    if name in model_names():
        return
    plant = MultibodyPlant(0.0)
    if field in ("nominal_posture", "torque_limits"):
        config = dataclasses.replace(BASE, **{field: {name: 0.1}})
    else:
        config = dataclasses.replace(BASE, **{field: name})
    message = assert_config_error(AddHumanoid, field, plant, config)
    assert repr(name) in message and ("close candidates" in message or "available" in message)
    assert not plant.is_finalized()
