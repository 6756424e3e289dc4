"""Whole-body DCM walking of the humanoid in closed loop (thesis ch. 5 in the ch. 4 QP)."""

import json

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.scenarios.walk import MakeWalkingDiagram, make_scenario
from loco_drake.scenarios.walk_run import run_walk


@pytest.fixture(scope="module")
def short_flat_walk(tmp_path_factory):
    """A 4-step flat walk with its outputs (replay included)."""
    out = tmp_path_factory.mktemp("walk_flat")
    metrics = run_walk(make_scenario("flat", num_steps=6), out, html=True, progress=False)
    return out, metrics


def test_short_flat_walk_meets_the_walking_bounds(short_flat_walk):
    """4 steps: no fall, every step completed, no QP failure, DCM error rms ≤ 2 cm,
    final pelvis within 5 cm of where the plan ends, feet land within 3 cm of their targets."""
    _, m = short_flat_walk
    assert m["fell"] is False
    assert m["steps_completed"] == m["steps_planned"] == 4
    assert m["qp"]["failures"] == 0
    assert m["dcm_error_rms_m"] <= 0.02
    assert m["final_pelvis_error_m"] <= 0.05
    assert m["foothold_error_max_m"] <= 0.03


def test_walk_writes_its_artifacts(short_flat_walk):
    """metrics.json, the Fig. 5.13-style plot, the log and the replay are written."""
    out, _ = short_flat_walk
    written = json.loads((out / "metrics.json").read_text())
    assert written["command"] == "walk"
    for plot in written["artifacts"]["plots"]:
        assert (out / plot).stat().st_size > 10_000
    assert (out / "replay.html").stat().st_size > 500_000
    log = np.load(out / "log.npz")
    assert log["dcm"].shape[1] == 3 and log["t"].size > 100


def test_controller_outputs_have_no_direct_feedthrough():
    """The planners and the QP controller publish from state (discrete updates)."""
    built = MakeWalkingDiagram(make_scenario("flat", num_steps=6))
    for system in (built.controller, built.planner):
        assert not system.HasAnyDirectFeedthrough(), system.get_name()


@pytest.mark.parametrize("overrides, match", [
    (dict(step_time=-0.8), "step_time=-0.8"),
    (dict(footsteps="hop"), "footsteps='hop'"),
    (dict(velocity_segments=[[0.0, float("nan"), 0.0, 0.0]]), "velocity_segments\\[0\\]"),
    (dict(step_length=2.0), "step"),
])
def test_bad_walks_are_rejected(overrides, match):
    """Negative times, unknown kinds, NaN commands and steps beyond the model's reach raise
    ConfigError naming the problem."""
    with pytest.raises(ConfigError, match=match):
        MakeWalkingDiagram(make_scenario("flat", **overrides))
