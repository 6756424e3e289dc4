"""Standing balance under the whole-body QP: closed loop, metrics, outputs, pushes, YAML."""

import dataclasses
import json

import pytest

from loco_drake.errors import ConfigError
from loco_drake.scenarios.stand import StandScenario, load_stand_scenario, stand_diagram
from loco_drake.scenarios.stand_run import run_stand

CONTRACT_KEYS = {"command", "scenario", "robot", "sim_time_s", "wall_time_s",
                 "realtime_factor", "fell", "fall_time_s", "qp", "controller_tick_ms_median",
                 "controller_tick_ms_p99", "artifacts"}


def _check_standing(metrics, duration):
    assert metrics["fell"] is False and metrics["fall_time_s"] is None
    assert metrics["com_error_end_m"] < 0.01
    assert metrics["qp"]["failures"] == 0
    assert metrics["qp"]["solves"] == pytest.approx(duration * 1000 + 1, abs=2)
    assert metrics["sim_time_s"] == pytest.approx(duration)


def test_stand_2s_writes_contract_outputs(tmp_path):
    """2 s of standing: no fall, CoM within 1 cm of its reference, no QP failure, one solve
    per millisecond; metrics.json carries the CONTRACT keys, plots and log exist."""
    metrics = run_stand(StandScenario(duration=2.0), tmp_path, html=False, progress=False)
    _check_standing(metrics, 2.0)
    written = json.loads((tmp_path / "metrics.json").read_text())
    assert CONTRACT_KEYS <= written.keys()
    assert {"solves", "failures", "solve_ms_median", "solve_ms_p99"} <= written["qp"].keys()
    for plot in written["artifacts"]["plots"]:
        assert (tmp_path / plot).exists()  # names relative to the output directory
    assert written["artifacts"]["html"] is None
    assert (tmp_path / "log.npz").exists()


@pytest.mark.slow
def test_stand_10s():
    """The full 10 s stand: no fall, CoM within 1 cm of its reference, no QP failure."""
    metrics = run_stand(StandScenario(duration=10.0), None, html=False, progress=False)
    _check_standing(metrics, 10.0)


def test_moderate_push_is_survived_and_a_huge_one_is_not():
    """A 60 N, 0.1 s forward torso push is survived (CoM back within 1 cm), while a
    1500 N push makes the robot fall; the simulation runs to its end in both cases."""
    base = StandScenario(duration=2.5, push_time=0.5, push_duration=0.1)
    ok = run_stand(dataclasses.replace(base, push_force=60.0), None, html=False, progress=False)
    assert not ok["fell"] and ok["qp"]["failures"] == 0
    assert ok["dcm_error_max_m"] > 0.005  # the push did move the robot
    bad = run_stand(dataclasses.replace(base, push_force=1500.0, duration=1.5), None,
                    html=False, progress=False)
    assert bad["fell"] and bad["fall_time_s"] > 0.5
    assert bad["sim_time_s"] == pytest.approx(1.5)


def test_stand_diagram_builds_with_named_systems():
    """stand_diagram() returns the Diagram with the controller, regulator and push."""
    diagram = stand_diagram()
    names = {s.get_name() for s in diagram.GetSystems()}
    assert {"whole_body_controller", "dcm_regulator", "torso_push"} <= names


def test_stand_scenario_yaml_and_validation(tmp_path):
    """A YAML scenario loads into the typed dataclass (nested WBC config too); unknown keys
    and invalid values raise ConfigError naming them."""
    path = tmp_path / "stand.yaml"
    path.write_text("duration: 3.5\npush_force: 40.0\npush_direction: y\n"
                    "wbc:\n  solver: osqp\n  posture_weight: 2.0\n")
    scenario = load_stand_scenario(path)
    assert scenario.duration == 3.5 and scenario.push_direction == "y"
    assert scenario.wbc.solver == "osqp" and scenario.wbc.posture_weight == 2.0
    (tmp_path / "bad.yaml").write_text("durration: 3.0\n")
    with pytest.raises(ConfigError):
        load_stand_scenario(tmp_path / "bad.yaml")
    (tmp_path / "bad2.yaml").write_text("push_direction: z\n")
    with pytest.raises(ConfigError, match="push_direction"):
        load_stand_scenario(tmp_path / "bad2.yaml")
    with pytest.raises(ConfigError, match="duration"):
        StandScenario(duration=-1.0)
