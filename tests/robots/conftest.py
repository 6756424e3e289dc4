"""Fixtures for the robot-description tests."""

import pytest
from robot_helpers import ROBOTS, make_plant


@pytest.fixture(params=ROBOTS)
def robot(request):
    """Each bundled robot as (plant, scene_graph, instance, config)."""
    return make_plant(request.param)
