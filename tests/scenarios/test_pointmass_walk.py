"""Point-mass walking scenarios (thesis §5.4.1) in closed loop, and their outputs."""

import json

import pytest

from loco_drake.errors import ConfigError
from loco_drake.scenarios.pointmass_walk import make_scenario
from loco_drake.scenarios.pointmass_walk_run import run_scenario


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
    (dict(step_time=-0.5), "step_time=-0.5"),
    (dict(dz_vrp=0.0), "dz_vrp=0.0"),
    (dict(k_xi=-1.0), "k_xi=-1.0"),
    (dict(terrain="moon"), "terrain='moon'"),
])
def test_bad_scenario_fields_raise(overrides, match):
    """Bad scenario values raise ConfigError naming field and value."""
    with pytest.raises(ConfigError, match=match):
        make_scenario("flat", **overrides)


def test_unknown_scenario_raises():
    """An unknown scenario name raises ConfigError listing the known ones."""
    with pytest.raises(ConfigError, match="scenario='moon'.*crater"):
        make_scenario("moon")
