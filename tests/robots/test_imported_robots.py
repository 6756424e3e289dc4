"""The published humanoids of ``example-robot-data`` (the ``robots`` extra) stand and walk
under the unchanged controllers: Talos (90 kg) and Unitree G1 (33 kg)."""

import pytest

from loco_drake.experiments.base import run_experiment
from loco_drake.experiments.registry import get_experiment
from loco_drake.robots.ingest import robots_extra_installed

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(not robots_extra_installed(), reason="needs the robots extra "
                                 "(pip install -e '.[robots]')")]


@pytest.mark.parametrize("robot", ["talos", "g1"])
def test_a_published_humanoid_stands(robot):
    """3 s of standing: no fall, no QP failure, the CoM within 1 mm of its reference."""
    stand = get_experiment("stand")
    metrics = run_experiment(stand, stand.make_config("still", robot=robot, duration=3.0),
                             html=False, progress=False).metrics
    assert metrics["completed"] and not metrics["fell"]
    assert metrics["qp"]["failures"] == 0 and metrics["com_error_end_m"] < 1e-3


@pytest.mark.parametrize("robot", ["talos", "g1"])
def test_a_published_humanoid_walks_flat(robot):
    """The flat walk (lengths scaled to the robot's legs): every one of its 12 steps, DCM
    error RMS at most 2 cm, footholds within 3 cm, no QP failure."""
    walk = get_experiment("walk")
    metrics = run_experiment(walk, walk.make_config("flat", robot=robot), html=False,
                             progress=False).metrics
    assert metrics["completed"] and not metrics["fell"]
    assert metrics["steps_completed"] == metrics["steps_planned"] >= 10
    assert metrics["dcm_error_rms_m"] <= 0.02
    assert metrics["foothold_error_max_m"] <= 0.03
    assert metrics["qp"]["failures"] == 0
