"""Standing balance under the whole-body QP: closed loop, metrics, outputs, pushes, YAML."""

import dataclasses
import json

import pytest

from loco_drake.errors import ConfigError
from loco_drake.experiments import run_experiment
from loco_drake.experiments.config import PushConfig
from loco_drake.experiments.stand.experiment import STAND
from loco_drake.experiments.stand.scenario import StandScenario

CONTRACT_KEYS = {"command", "scenario", "robot", "sim_time_s", "wall_time_s",
                 "realtime_factor", "fell", "fall_time_s", "qp", "controller_tick_ms_median",
                 "controller_tick_ms_p99", "artifacts", "completed", "failure"}


def _stand(scenario, out=None):
    return run_experiment(STAND, scenario, out, html=False, progress=False).metrics


def _check_standing(metrics, duration):
    assert metrics["completed"] is True and metrics["failure"] is None
    assert metrics["fell"] is False and metrics["fall_time_s"] is None
    assert metrics["com_error_end_m"] < 0.01
    assert metrics["qp"]["failures"] == 0
    assert metrics["qp"]["solves"] == pytest.approx(duration * 1000 + 1, abs=2)
    assert metrics["sim_time_s"] == pytest.approx(duration)
    # standing still, the QP meets its CoM wrench and stance feet almost exactly
    residuals = metrics["qp_task_residuals"]
    assert residuals["com_force_N"]["p95"] < 1.0
    assert residuals["com_torque_Nm"]["p95"] < 0.5
    assert residuals["stance_foot_mps2"]["p95"] < 0.01
    assert residuals["swing_foot_mps2"]["median"] is None


def test_stand_2s_writes_contract_outputs(tmp_path):
    """2 s of standing: no fall, CoM within 1 cm of its reference, no QP failure, one solve
    per millisecond; metrics.json carries the CONTRACT keys, plots and log exist."""
    out = tmp_path / "stand"
    metrics = _stand(StandScenario(duration=2.0), out)
    _check_standing(metrics, 2.0)
    written = json.loads((out / "metrics.json").read_text())
    assert CONTRACT_KEYS <= written.keys()
    assert {"solves", "failures", "solve_ms_median", "solve_ms_p99"} <= written["qp"].keys()
    for plot in written["artifacts"]["plots"]:
        assert (out / plot).exists()  # names relative to the output directory
    assert written["artifacts"]["html"] is None
    assert (out / "log.npz").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["stand"]  # no temporary left


@pytest.mark.slow
def test_stand_10s():
    """The full 10 s stand: no fall, CoM within 1 cm of its reference, no QP failure."""
    _check_standing(_stand(STAND.make_config("still")), 10.0)


def test_moderate_push_is_survived_and_a_huge_one_is_not():
    """A 60 N, 0.1 s forward torso push is survived (CoM back within 1 cm), while a
    1500 N push makes the robot fall; the simulation runs to its end in both cases."""
    base = StandScenario(duration=2.5, push=PushConfig(start=0.5, duration=0.1, height=0.25))
    ok = _stand(dataclasses.replace(base, push=dataclasses.replace(base.push, force=60.0)))
    assert not ok["fell"] and ok["qp"]["failures"] == 0
    assert ok["dcm_error_max_m"] > 0.005  # the push did move the robot
    bad = _stand(dataclasses.replace(base, push=dataclasses.replace(base.push, force=1500.0),
                                     duration=1.5))
    assert bad["fell"] and bad["fall_time_s"] > 0.5
    assert bad["sim_time_s"] == pytest.approx(1.5)


def test_stand_diagram_builds_with_named_systems():
    """The registered stand experiment's diagram has the controller, regulator and push."""
    names = {s.get_name() for s in STAND.diagram().GetSystems()}
    assert {"whole_body_controller", "dcm_regulator", "torso_push"} <= names


def test_stand_presets_load_with_descriptions():
    """Every stand preset loads (named after its file) and has a one-line description."""
    descriptions = STAND.descriptions()
    assert {"still", "push"} <= descriptions.keys()
    for name, text in descriptions.items():
        assert text and "\n" not in text
        assert STAND.make_config(name).name == name
    assert STAND.make_config("push").push.force > 0


def test_stand_scenario_yaml_and_validation(tmp_path):
    """A YAML scenario loads into the typed dataclass (nested push and WBC configs too);
    unknown keys and invalid values raise ConfigError naming them."""
    path = tmp_path / "stand.yaml"
    path.write_text("duration: 3.5\npush:\n  force: 40.0\n  direction: y\n"
                    "wbc:\n  solver: osqp\n  posture_weight: 2.0\n")
    scenario = STAND.load_config(path)
    assert scenario.name == "stand" and scenario.duration == 3.5
    assert scenario.push.direction == "y" and scenario.push.force == 40.0
    assert scenario.push.start == 1.0  # the defaults stay where the file is silent
    assert scenario.wbc.solver == "osqp" and scenario.wbc.posture_weight == 2.0
    (tmp_path / "bad.yaml").write_text("durration: 3.0\n")
    with pytest.raises(ConfigError, match="durration"):
        STAND.load_config(tmp_path / "bad.yaml")
    (tmp_path / "bad2.yaml").write_text("push: {direction: z}\n")
    with pytest.raises(ConfigError, match="push.direction"):
        STAND.load_config(tmp_path / "bad2.yaml")
    with pytest.raises(ConfigError, match="duration"):
        StandScenario(duration=-1.0)


def test_push_search_returns_the_shared_result_shape(monkeypatch):
    """The stand push search brackets and bisects with the shared ``SearchResult``: a fake
    survival rule at 300 N gives survived <= 300 < failed within the tolerance."""
    monkeypatch.setattr(type(STAND), "survives_push", lambda self, config, f: f <= 300.0)
    found = STAND.largest_survived_push(StandScenario(), low=0.0, high=100.0, tolerance=5.0)
    assert found.parameter == "push_force_n"
    assert found.survived <= 300.0 < found.failed and found.failed - found.survived <= 5.0
    assert [t.value for t in found.trials][:3] == [100.0, 200.0, 400.0]


def test_visualization_is_drakes_config(tmp_path):
    """The replay's settings are Drake's ``VisualizationConfig`` inside the simulation
    config: a YAML frame period loads and reaches the recording visualizer; what the
    replay cannot record (contacts) is a ConfigError naming the field."""
    from pydrake.geometry import Meshcat

    path = tmp_path / "viz.yaml"
    path.write_text("simulation:\n  visualization:\n    publish_period: 0.05\n")
    scenario = STAND.load_config(path)
    assert scenario.simulation.visualization.publish_period == 0.05
    built = STAND.build(dataclasses.replace(scenario, duration=0.1), Meshcat())
    assert built.visualizer.get_mutable_recording().frames_per_second() == pytest.approx(20.0)
    (tmp_path / "contacts.yaml").write_text(
        "simulation:\n  visualization:\n    publish_contacts: true\n")
    with pytest.raises(ConfigError, match="simulation.visualization.publish_contacts"):
        STAND.load_config(tmp_path / "contacts.yaml")


def test_overrides_of_nested_configs_merge_field_by_field():
    """``make_config(preset, push={...})`` changes only the named fields of the nested
    config; a misspelt nested field is a ConfigError naming the dotted path."""
    preset = STAND.make_config("push")
    config = STAND.make_config("push", push={"force": 50.0})
    assert config.push.force == 50.0
    assert dataclasses.replace(config.push, force=preset.push.force) == preset.push
    with pytest.raises(ConfigError, match="push.forc"):
        STAND.make_config("push", push={"forc": 50.0})


def test_regulator_outputs_match_drakes_com_and_the_tracking_law():
    """At a moved, moving plant state the regulator's ``com_dcm`` is Drake's CoM position
    and velocity with ``ξ = x + b ẋ`` (5.20), and ``com_force_desired`` is (5.63) with the
    DCM and VRP references at the standing CoM: ``m/b² ((x - r) - (1 + b k_ξ)(ξ - r)) + m g``."""
    import numpy as np

    from loco_drake.experiments.stand.diagram import MakeStandDiagram

    built = MakeStandDiagram(StandScenario())
    plant, regulator = built.plant, built.regulator
    root = built.diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(root)
    rng = np.random.default_rng(3)
    q = built.q0 + 0.02 * rng.standard_normal(built.q0.size)
    q[:4] /= np.linalg.norm(q[:4])
    v = 0.3 * rng.standard_normal(plant.num_velocities(built.robot_instance))
    plant.SetPositions(plant_context, built.robot_instance, q)
    plant.SetVelocities(plant_context, built.robot_instance, v)
    x = plant.CalcCenterOfMassPositionInWorld(plant_context, [built.robot_instance])
    xd = plant.CalcCenterOfMassTranslationalVelocityInWorld(plant_context, [built.robot_instance])
    context = regulator.GetMyContextFromRoot(root)
    b, k, m, r = regulator.b, regulator.k_xi, regulator.mass, built.com_reference
    xi = x + b * xd
    np.testing.assert_allclose(regulator.GetOutputPort("com_dcm").Eval(context),
                               np.concatenate([x, xd, xi]), atol=1e-9)
    force = m / b**2 * ((x - r) - (1 + b * k) * (xi - r)) + [0.0, 0.0, m * regulator.gravity]
    np.testing.assert_allclose(regulator.GetOutputPort("com_force_desired").Eval(context),
                               force, rtol=1e-9, atol=1e-7)
    assert np.linalg.norm(xd) > 0.05 and np.linalg.norm(force[:2]) > 1.0
