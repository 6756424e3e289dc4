"""Point-mass walking scenarios (thesis §5.4.1) in closed loop, and their outputs."""

import json

import pytest

from loco_drake.errors import ConfigError
from loco_drake.experiments import run_experiment
from loco_drake.experiments.pointmass_walk.experiment import POINTMASS_WALK


def make_scenario(name, **overrides):
    """The preset ``name`` of point-mass walking with fields overridden."""
    return POINTMASS_WALK.make_config(name, **overrides)


def run_scenario(scenario, out=None, html=True, progress=True):
    """The metrics of a run of ``scenario`` (written into ``out`` when given)."""
    return run_experiment(POINTMASS_WALK, scenario, out, html=html, progress=progress).metrics


def test_short_flat_walk_tracks_its_plan(tmp_path):
    """Undisturbed on flat ground: no fall, DCM error < 1 cm rms, footholds within 1 cm."""
    metrics = run_scenario(make_scenario("flat", num_steps=8), tmp_path, html=False,
                           progress=False)
    assert metrics["fell"] is False
    assert metrics["steps_completed"] == 7
    assert metrics["dcm_error_rms_m"] < 0.01
    assert metrics["foothold_error_max_m"] < 0.01
    written = json.loads((tmp_path / "metrics.json").read_text())
    assert written["scenario"] == "flat"
    for plot in written["artifacts"]["plots"]:
        assert (tmp_path / plot).stat().st_size > 10_000


def test_crater_survives_and_returns_to_the_plan():
    """§5.4.1 with observer: survives force and pushes; last 4 footholds within 2 cm;
    observer estimate within 5 N of the 58.86 N force 1 s after it starts."""
    metrics = run_scenario(make_scenario("crater"), None, html=False, progress=False)
    assert metrics["fell"] is False
    assert metrics["steps_completed"] == metrics["steps_planned"]
    assert metrics["foothold_error_final_m"] <= 0.02
    assert metrics["foothold_error_max_m"] > 0.1  # the steps really were adjusted
    assert metrics["observer_force_error_n"] < 5.0


def test_crater_without_observer_survives_with_larger_ecmp_offsets():
    """Without observer/leaning the walk survives, but the desired eCMP strays further
    from the stance foot while the lateral force acts."""
    with_obs = run_scenario(make_scenario("crater"), None, html=False, progress=False)
    without = run_scenario(make_scenario("crater", observer=False), None, html=False,
                           progress=False)
    assert without["fell"] is False
    assert without["foothold_error_final_m"] <= 0.02
    assert (without["ecmp_offset_during_force_rms_m"]
            > 1.2 * with_obs["ecmp_offset_during_force_rms_m"])


def test_without_step_adjustment_the_crater_push_is_fatal():
    """Step adjustment is what saves the point-foot biped: without it, it falls."""
    metrics = run_scenario(make_scenario("crater", step_adjustment=False), None, html=False,
                           progress=False)
    assert metrics["fell"] is True


@pytest.mark.parametrize("overrides, match", [
    ({"step_time": -0.5}, "step_time=-0.5"),
    ({"dz_vrp": 0.0}, "dz_vrp=0.0"),
    ({"k_xi": -1.0}, "k_xi=-1.0"),
    ({"terrain": "moon"}, "terrain='moon'"),
])
def test_bad_scenario_fields_raise(overrides, match):
    """Bad scenario values raise ConfigError naming field and value."""
    with pytest.raises(ConfigError, match=match):
        make_scenario("flat", **overrides)


def test_unknown_scenario_raises():
    """An unknown scenario name raises ConfigError listing the known ones."""
    with pytest.raises(ConfigError, match="scenario='moon'.*crater"):
        make_scenario("moon")


@pytest.mark.parametrize("yaml_text, match", [
    ("preview_steps: .nan\n", "preview_steps=nan"),
    ("k_xi: fast\n", "k_xi"),
    ("forces:\n  - {start: 2.0, end: 1.0, force: [0, 10, 0]}\n", "end=1.0"),
    ("pushes:\n  - {time: 1.0, delta_v: [0, 1]}\n", "pushes\\[0\\].delta_v"),
    ("duration: -1.0\n", "duration=-1.0"),
])
def test_yaml_config_errors_name_the_field(tmp_path, yaml_text, match):
    """A point-mass walk from YAML: NaN integers, strings for gains, empty force intervals
    and pushes of the wrong size raise ConfigError naming the field."""
    path = tmp_path / "bad.yaml"
    path.write_text(yaml_text)
    with pytest.raises(ConfigError, match=match):
        POINTMASS_WALK.load_config(path)


def test_crater_preset_holds_the_thesis_perturbations():
    """The ``crater`` preset: 22 footholds on the crater, 58.86 N sideways 2.25–6.75 s and
    the two 1 m/s pushes; the simulation ends one step after the plan."""
    config = make_scenario("crater")
    assert (config.terrain, config.num_steps, config.end_time) == ("crater", 22, 11.5)
    assert [(f.start, f.end, f.force) for f in config.forces] == [(2.25, 6.75,
                                                                  [0.0, 58.86, 0.0])]
    assert [(p.time, p.delta_v) for p in config.pushes] == [(2.75, [0.0, 1.0, 0.0]),
                                                            (3.75, [0.0, 0.0, -1.0])]
