"""Malformed robot YAML and unknown names: one-line ConfigErrors naming file, field and value.

Covers :func:`load_robot_config` on broken files (syntax, types, unknown keys, missing,
directory, unreadable, not UTF-8), the name checks of :func:`AddHumanoid` (run before
anything looks a body up) and the ``loco-drake`` command line on such files.
"""

import dataclasses
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from pydrake.multibody.plant import MultibodyPlant

from loco_drake.errors import ConfigError
from loco_drake.robots.config import bundled_config_path, load_robot_config
from loco_drake.robots.model import AddHumanoid, nominal_positions, validate_against_plant

BUNDLED = bundled_config_path("loco_humanoid")
TEXT = BUNDLED.read_text()


@pytest.fixture
def robot_dir(tmp_path):
    """A directory holding a copy of the bundled URDF, for edited copies of its YAML."""
    shutil.copy(BUNDLED.with_suffix(".urdf"), tmp_path / "loco_humanoid.urdf")
    return tmp_path


def write_yaml(directory: Path, text: str, name: str = "robot.yaml") -> Path:
    path = directory / name
    path.write_text(text)
    return path


def edited(old: str, new: str) -> str:
    """The bundled YAML with the first ``old`` replaced by ``new`` (which must be there)."""
    assert old in TEXT, old
    return TEXT.replace(old, new, 1)


def load_error(path) -> str:
    """The message of the ConfigError that loading ``path`` raises (and nothing else)."""
    with pytest.raises(ConfigError) as info:
        load_robot_config(path)
    message = str(info.value)
    assert "\n" not in message, message
    return message


MALFORMED = {
    "unclosed flow sequence": (edited("  - [0.16, 0.05, -0.08]", "  - [0.16, 0.05, -0.08"),
                               ["YAML syntax error at line"]),
    "tab indentation": (edited("  left_knee: 0.4", "\tleft_knee: 0.4"),
                        ["YAML syntax error at line"]),
    "bad mapping": (edited("friction: 0.8", "friction: 0.8: 0.9"), ["YAML syntax error"]),
    "string for friction": (edited("friction: 0.8", "friction: abc"),
                            ["friction='abc'", "number"]),
    "bool for friction": (edited("friction: 0.8", "friction: true"),
                          ["friction=True", "number"]),
    "list for leg_length": (edited("leg_length: 0.83", "leg_length: [1, 2]"),
                            ["leg_length=[1, 2]", "number"]),
    "null for leg_length": (edited("leg_length: 0.83", "leg_length: ~"),
                            ["leg_length=None", "number"]),
    "string angle": (edited("  left_knee: 0.4", "  left_knee: bent"),
                     ["nominal_posture['left_knee']='bent'"]),
    "list for nominal_posture": (edited("nominal_posture:\n", "nominal_posture: [1, 2]\n_x:\n"),
                                 ["nominal_posture=[1, 2]", "mapping"]),
    "null torque limit": (edited("  waist_yaw: 150.0", "  waist_yaw:"),
                          ["torque_limits['waist_yaw']=None"]),
    "integer joint name": (edited("  left_knee: 0.4", "  7: 0.4"),
                           ["nominal_posture key 7", "string"]),
    "scalar sole_corners": (re.sub(r"sole_corners:\n(  - .*\n)+", "sole_corners: 5\n", TEXT),
                            ["sole_corners=5", "list"]),
    "string in a corner": (edited("  - [0.16, 0.05, -0.08]", "  - [0.16, front, -0.08]"),
                           ["sole_corners[0][1]='front'"]),
    "short corner": (edited("  - [0.16, 0.05, -0.08]", "  - [0.16, 0.05]"),
                     ["sole_corners", "N x 3"]),
    "integer name": (edited("name: loco_humanoid", "name: 42"), ["name=42", "string"]),
    "mapping for a body": (edited("torso_body: torso", "torso_body: {a: 1}"),
                           ["torso_body={'a': 1}", "string"]),
    "unknown key": (TEXT + "frction: 0.5\n", ["unknown field 'frction'", "'friction'"]),
    "integer key": (TEXT + "3: 4\n", ["unknown field 3"]),
    "list document": ("- 1\n- 2\n", ["document is a list"]),
    "scalar document": ("just text\n", ["document is a str"]),
    "empty file": ("", ["empty"]),
    "only comments": ("# nothing here\n", ["empty"]),
    "impossible date": (TEXT + "built: 2024-13-01\n", ["month must be in 1..12"]),
    "negative friction": (edited("friction: 0.8", "friction: -1.0"), ["friction=-1.0"]),
    "nan angle": (edited("  left_knee: 0.4", "  left_knee: .nan"),
                  ["nominal_posture['left_knee']"]),
}


@pytest.mark.parametrize("case", list(MALFORMED))
def test_malformed_yaml_is_one_line_config_error(tmp_path, case):
    """Every malformed robot YAML (syntax error, wrong type, unknown key, wrong document
    shape, invalid value) raises ConfigError (never another type) with a one-line message
    that names the file and, where there is one, the field and the offending value."""
    text, expected = MALFORMED[case]
    path = write_yaml(tmp_path, text)
    message = load_error(path)
    assert str(path) in message
    for part in expected:
        assert part in message, message


def test_syntax_error_names_line_and_column(tmp_path):
    """A YAML syntax error reports the 1-based line and column PyYAML found it at."""
    lines = TEXT.splitlines()
    row = next(i for i, line in enumerate(lines) if line.startswith("friction:"))
    lines[row] = "friction: [0.8"
    message = load_error(write_yaml(tmp_path, "\n".join(lines) + "\n"))
    assert re.search(r"line \d+, column \d+", message), message


def test_missing_file_and_directory(tmp_path):
    """A missing .yaml path and a directory raise ConfigError naming the path."""
    missing = tmp_path / "nope.yaml"
    assert "does not exist" in load_error(missing) and str(missing) in load_error(missing)
    folder = tmp_path / "folder.yaml"
    folder.mkdir()
    message = load_error(folder)
    assert "directory" in message and str(folder) in message
    assert "directory" in load_error(tmp_path)


def test_a_folder_named_like_a_bundled_robot_does_not_hide_it(tmp_path, monkeypatch):
    """In a working directory holding a folder ``loco_humanoid`` (say, an output folder),
    the name still loads the bundled robot."""
    from loco_drake.robots.config import load_robot_config

    monkeypatch.chdir(tmp_path)
    (tmp_path / "loco_humanoid").mkdir()
    config = load_robot_config("loco_humanoid")
    assert config.name == "loco_humanoid" and Path(config.source_file).name == "loco_humanoid.yaml"


def test_unreadable_file(tmp_path, monkeypatch):
    """A file that cannot be read raises ConfigError naming it and the OS reason."""
    path = write_yaml(tmp_path, TEXT)

    def refuse(self, *args, **kwargs):
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "read_text", refuse)
    message = load_error(path)
    assert str(path) in message and "Permission denied" in message


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root reads any file")
def test_unreadable_file_on_disk(tmp_path):
    """A file without read permission raises ConfigError naming it."""
    path = write_yaml(tmp_path, TEXT)
    path.chmod(0)
    try:
        assert "cannot be read" in load_error(path)
    finally:
        path.chmod(0o644)


def test_not_utf8(tmp_path):
    """A file that is not UTF-8 text raises ConfigError naming it and the bad byte."""
    path = tmp_path / "binary.yaml"
    path.write_bytes(b"name: \xff\xfe\n")
    message = load_error(path)
    assert str(path) in message and "UTF-8" in message and "0xff" in message


def test_bad_path_argument_types():
    """A path argument that is neither a string nor a path raises ConfigError."""
    for value in (None, 3, 1.5, ["loco_humanoid"], ""):
        with pytest.raises(ConfigError, match="robot="):
            load_robot_config(value)


def test_loaded_config_records_its_file(robot_dir):
    """The loader records the YAML file, which later messages name."""
    path = write_yaml(robot_dir, TEXT)
    config = load_robot_config(path)
    assert config.source_file == str(path.resolve())
    assert config.where == f"robot config {str(path.resolve())!r}: "
    assert load_robot_config("loco_humanoid").source_file == str(BUNDLED.resolve())


UNKNOWN_NAMES = [
    ("pelvis_body", "pelvis_body: pelvis ", "pelvis_body: pelvsi ", "pelvsi", "'pelvis'"),
    ("torso_body", "torso_body: torso", "torso_body: torsoo", "torsoo", "'torso'"),
    ("left_foot_body", "left_foot_body: left_foot ", "left_foot_body: left_fot ", "left_fot",
     "'left_foot'"),
    ("right_sole_frame", "right_sole_frame: right_sole", "right_sole_frame: rigt_sole",
     "rigt_sole", "'right_sole'"),
    ("nominal_posture", "  left_knee: 0.4", "  left_kne: 0.4", "left_kne", "'left_knee'"),
    ("torque_limits", "  waist_yaw: 150.0", "  waist_yw: 150.0", "waist_yw", "'waist_yaw'"),
]


@pytest.mark.parametrize("field, old, new, bad, candidate", UNKNOWN_NAMES,
                         ids=[c[0] for c in UNKNOWN_NAMES])
def test_unknown_name_fails_in_add_humanoid(robot_dir, field, old, new, bad, candidate):
    """AddHumanoid checks every name right after parsing, before Finalize and before any
    body lookup: an unknown body/frame/joint raises a ConfigError naming the file, the
    field, the bad name and close candidates (not Drake's GetBodyByName error)."""
    config = load_robot_config(write_yaml(robot_dir, edited(old, new)))
    plant = MultibodyPlant(0.0)
    with pytest.raises(ConfigError) as info:
        AddHumanoid(plant, config)
    message = str(info.value)
    assert not plant.is_finalized()
    for part in (str(robot_dir / "robot.yaml"), field, repr(bad), "close candidates", candidate):
        assert part in message, message


@pytest.mark.parametrize("field, old, new, bad, candidate", UNKNOWN_NAMES,
                         ids=[c[0] for c in UNKNOWN_NAMES])
def test_unknown_name_fails_in_nominal_positions(field, old, new, bad, candidate):
    """nominal_positions (as called on scenario scratch plants) names an unknown body or
    joint of a config changed after the model was added, instead of raising Drake's
    lookup error; validate_against_plant gives the same error."""
    config = load_robot_config("loco_humanoid")
    plant = MultibodyPlant(0.0)
    instance = AddHumanoid(plant, config)
    plant.Finalize()
    key, value = new.strip().split(": ")
    if field in ("nominal_posture", "torque_limits"):
        mapping = dict(getattr(config, field))
        del mapping[old.strip().split(":")[0]]
        mapping[key] = float(value)
        broken = dataclasses.replace(config, **{field: mapping})
    else:
        broken = dataclasses.replace(config, **{field: value})
    for check in (nominal_positions, validate_against_plant):
        with pytest.raises(ConfigError, match=rf"{field}.*'{bad}'.*close candidates.*{candidate}"):
            check(plant, broken, instance) if check is nominal_positions else check(
                broken, plant, instance)


def test_joints_of_the_wrong_kind(robot_dir):
    """A nominal angle for a weld joint, a torque limit for an unactuated joint and a
    pelvis that hangs from a joint raise ConfigError naming field and name."""
    cases = [
        (edited("  left_knee: 0.4", "  left_knee: 0.4\n  neck_joint: 0.1"),
         ["nominal_posture", "'neck_joint'", "weld"]),
        (edited("  waist_yaw: 150.0", "  waist_yaw: 150.0\n  neck_joint: 5.0"),
         ["torque_limits", "'neck_joint'", "no actuator"]),
        (edited("pelvis_body: pelvis ", "pelvis_body: torso "),
         ["pelvis_body='torso'", "waist_pitch", "['pelvis']"]),
    ]
    for text, parts in cases:
        config = load_robot_config(write_yaml(robot_dir, text))
        with pytest.raises(ConfigError) as info:
            AddHumanoid(MultibodyPlant(0.0), config)
        for part in parts:
            assert part in str(info.value), str(info.value)


def test_model_file_problems(robot_dir):
    """A model file that is missing, a directory or not a robot model raises ConfigError
    naming model_file; so does adding to a finalized plant."""
    (robot_dir / "dir.urdf").mkdir()
    (robot_dir / "junk.urdf").write_text("<robot name='x'><link></robot>")
    for model, part in (("gone.urdf", "does not exist"), ("dir.urdf", "is not a file"),
                        ("junk.urdf", "cannot be loaded")):
        config = load_robot_config(write_yaml(
            robot_dir, edited("model_file: loco_humanoid.urdf", f"model_file: {model}")))
        with pytest.raises(ConfigError) as info:
            AddHumanoid(MultibodyPlant(0.0), config)
        message = str(info.value)
        assert "model_file=" in message and part in message and "\n" not in message
    plant = MultibodyPlant(0.0)
    plant.Finalize()
    with pytest.raises(ConfigError, match="finalized"):
        AddHumanoid(plant, load_robot_config("loco_humanoid"))


def test_stand_and_walk_builders_report_the_name_first(robot_dir):
    """The stand and walk diagram builders (which compute the nominal stance on scratch
    plants) fail with the closest-candidates ConfigError for an unknown pelvis_body."""
    from loco_drake.experiments.stand.diagram import MakeStandDiagram
    from loco_drake.experiments.stand.scenario import StandScenario
    from loco_drake.experiments.walk.diagram import MakeWalkingDiagram
    from loco_drake.experiments.walk.experiment import WALK

    path = str(write_yaml(robot_dir, edited("pelvis_body: pelvis ", "pelvis_body: pelvsi ")))
    for build in (lambda: MakeStandDiagram(StandScenario(robot=path, duration=0.01)),
                  lambda: MakeWalkingDiagram(WALK.make_config("flat", robot=path))):
        with pytest.raises(ConfigError, match=r"pelvis_body: unknown body 'pelvsi'.*'pelvis'"):
            build()


# ----------------------------------------------------------------------------- command line


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "loco_drake.cli", *args],
                          check=False, capture_output=True, text=True, timeout=300)


def assert_one_error_line(result: subprocess.CompletedProcess, *parts: str) -> None:
    lines = result.stderr.splitlines()
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr, result.stderr
    assert len(lines) == 1 and lines[0].startswith("loco-drake: error:"), result.stderr
    for part in parts:
        assert part in lines[0], lines[0]


@pytest.mark.parametrize("command", ["stand", "walk", "run"])
def test_cli_yaml_syntax_error(robot_dir, tmp_path, command):
    """`loco-drake <command> --robot` on a YAML file with a syntax error prints exactly one
    `loco-drake: error:` line naming the file and exits 2, without a traceback."""
    path = write_yaml(robot_dir, edited("friction: 0.8", "friction: [0.8"))
    result = run_cli(command, "--robot", str(path), "--duration", "0.01", "--no-html",
                     "--out", str(tmp_path / "out"))
    assert_one_error_line(result, str(path), "YAML syntax error")


@pytest.mark.parametrize("command", ["stand", "walk", "run"])
def test_cli_unknown_pelvis_body(robot_dir, tmp_path, command):
    """`loco-drake <command> --robot` with an unknown pelvis_body prints exactly one
    `loco-drake: error:` line naming pelvis_body, the bad name and the close candidate,
    and exits 2, without a traceback."""
    path = write_yaml(robot_dir, edited("pelvis_body: pelvis ", "pelvis_body: pelvsi "))
    result = run_cli(command, "--robot", str(path), "--duration", "0.01", "--no-html",
                     "--out", str(tmp_path / "out"))
    assert_one_error_line(result, "pelvis_body", "'pelvsi'", "close candidates", "'pelvis'")
    assert not (tmp_path / "out" / "metrics.json").exists()
