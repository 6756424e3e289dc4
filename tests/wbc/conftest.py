"""Fixtures for the whole-body controller tests."""

import pytest

from loco_drake.robots.config import load_robot_config
from loco_drake.wbc.config import WbcConfig
from loco_drake.wbc.controller import WholeBodyControl


@pytest.fixture(scope="module")
def robot():
    """The bundled humanoid's config."""
    return load_robot_config("loco_humanoid")


@pytest.fixture(scope="module")
def wbc(robot):
    """A DAQP-backed controller with the default config."""
    return WholeBodyControl(robot, WbcConfig())
