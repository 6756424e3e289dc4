"""Standing and running fall heights left unset come from the robot's leg length."""

import dataclasses

import pytest

from loco_drake.experiments.registry import get_experiment
from loco_drake.experiments.run import scenario as run_scenario
from loco_drake.experiments.stand import scenario as stand_scenario
from loco_drake.robots.config import load_robot_config

CASES = (("stand", stand_scenario), ("run", run_scenario))


@pytest.mark.parametrize("name, module", CASES)
def test_fall_heights_scale_with_the_leg_length(name, module):
    """The bundled humanoid keeps 0.55 m (CoM, standing) and 0.5 m (pelvis, running)
    exactly; a robot with 0.6 m legs gets them times 0.6/0.83; a given value stays, and the
    experiment's prepare step applies the rule to the config it simulates."""
    experiment = get_experiment(name)
    bundled = load_robot_config("loco_humanoid")
    config = experiment.make_config()
    assert config.fall_height is None
    assert module.robot_defaults(config, bundled).fall_height == module.FALL_HEIGHT
    assert experiment.prepare(config)[0].fall_height == module.FALL_HEIGHT
    assert (stand_scenario.FALL_HEIGHT, run_scenario.FALL_HEIGHT) == (0.55, 0.5)
    short = dataclasses.replace(bundled, leg_length=0.6)
    assert module.robot_defaults(config, short).fall_height == pytest.approx(
        module.FALL_HEIGHT * 0.6 / 0.83)
    given = experiment.make_config(fall_height=0.3)
    assert module.robot_defaults(given, short).fall_height == 0.3


@pytest.mark.parametrize("name", ("stand", "run"))
def test_a_bad_fall_height_names_the_field(name):
    from loco_drake.errors import ConfigError

    with pytest.raises(ConfigError, match="fall_height"):
        get_experiment(name).make_config(fall_height=-0.1)
