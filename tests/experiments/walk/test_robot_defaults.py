"""Walking lengths left unset come from the robot: the bundled humanoid's scaled by the
robot's leg length."""

import dataclasses

import pytest

from loco_drake.experiments.registry import get_experiment
from loco_drake.experiments.walk import scenario as walk_scenario
from loco_drake.experiments.walk.scenario import robot_defaults
from loco_drake.robots.config import REFERENCE_LEG_LENGTH, load_robot_config
from loco_drake.walking.footstep_generation import FIG_5_12_HEIGHT_CHANGES

WALK = get_experiment("walk")


def test_the_bundled_humanoid_keeps_its_lengths_exactly():
    """Scale exactly 1: step 0.25 m, tread 0.32 m, clearance 0.08 m, fall height 0.5 m and
    the Fig. 5.12 stairs, bit for bit."""
    robot = load_robot_config("loco_humanoid")
    assert robot.length_scale == 1.0 and robot.leg_length == REFERENCE_LEG_LENGTH
    config = robot_defaults(WALK.make_config("flat"), robot)
    assert (config.footsteps.step_length, config.footsteps.tread_length,
            config.swing.clearance, config.fall_height) == (0.25, 0.32, 0.08, 0.5)
    assert config.footsteps.stair_heights == list(FIG_5_12_HEIGHT_CHANGES)


def test_another_robot_gets_them_scaled_and_explicit_values_stay():
    """A robot with other legs gets every unset length times its leg length over 0.83 m;
    a value the scenario sets (the stairs' clearance, a step length) is kept as given."""
    robot = dataclasses.replace(load_robot_config("loco_humanoid"), leg_length=0.6)
    scale = 0.6 / 0.83
    config = robot_defaults(WALK.make_config("stairs"), robot)
    assert config.footsteps.step_length == pytest.approx(walk_scenario.STEP_LENGTH * scale)
    assert config.footsteps.tread_length == pytest.approx(walk_scenario.TREAD_LENGTH * scale)
    assert config.fall_height == pytest.approx(walk_scenario.FALL_HEIGHT * scale)
    assert config.footsteps.stair_heights == pytest.approx(
        [h * scale for h in FIG_5_12_HEIGHT_CHANGES])
    assert config.swing.clearance == 0.10  # set by the stairs preset
    given = robot_defaults(WALK.make_config("flat", footsteps={"step_length": 0.3}), robot)
    assert given.footsteps.step_length == 0.3
    assert given.swing.clearance == pytest.approx(walk_scenario.SWING_CLEARANCE * scale)
    assert robot_defaults(given, robot) == given  # resolving twice changes nothing


def test_the_adjustment_freeze_time_reaches_the_planner():
    """dcm.adjustment_freeze_time (default 0.05 s) is the walking planner's freeze time."""
    from loco_drake.robots.config import load_robot_config

    robot = load_robot_config("loco_humanoid")
    assert WALK.make_config("flat").dcm.planner_params(0.9, robot).adjustment_freeze_time \
        == 0.05
    config = WALK.make_config("flat", dcm={"adjustment_freeze_time": 0.15})
    assert config.dcm.planner_params(0.9, robot).adjustment_freeze_time == 0.15
