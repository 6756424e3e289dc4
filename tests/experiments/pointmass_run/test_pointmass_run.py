"""Point-mass BID running scenarios (thesis §6.8.1) in closed loop, and their outputs."""

import json

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.experiments import run_experiment
from loco_drake.experiments.pointmass_run.experiment import POINTMASS_RUN
from loco_drake.experiments.pointmass_run.scenario import ForceIntervalConfig

make_config = POINTMASS_RUN.make_config


def _metrics(config, out=None) -> dict:
    return run_experiment(POINTMASS_RUN, config, out, html=False, progress=False).metrics


def test_short_unperturbed_run_tracks_footholds_and_apexes(tmp_path):
    """Undisturbed at 2 m/s for 6+ strides: no fall, every foothold after the first within
    1 cm of its target, every apex within 1 mm, no safeguard or planner failure; the
    outputs are written."""
    out = tmp_path / "flat"
    metrics = _metrics(make_config("flat", duration=3.6), out)
    assert metrics["fell"] is False
    assert metrics["steps_completed"] >= 7
    assert metrics["foothold_error_max_m"] < 0.01
    assert metrics["apex_error_max_m"] < 0.001
    assert metrics["safeguard_count"] == 0 and metrics["planner_failures"] == 0
    written = json.loads((out / "metrics.json").read_text())
    assert written["scenario"] == "flat" and written["artifacts"]["html"] is None
    for plot in written["artifacts"]["plots"]:
        assert (out / plot).stat().st_size > 10_000
    log = np.load(out / "log.npz")
    assert log["footholds_executed"].shape == (metrics["steps_completed"], 3)


def test_short_vertical_perturbation_is_survived():
    """A -50 N vertical force for 1.5 s (short Fig. 6.10 protocol) is survived and the
    footholds are back on target within 1 cm by the end."""
    config = make_config(
        "perturb-z", duration=4.5, forces=[ForceIntervalConfig(1.0, 2.5, [0.0, 0.0, -50.0])]
    )
    metrics = _metrics(config)
    assert metrics["fell"] is False
    assert metrics["planner_failures"] == 0
    assert metrics["foothold_error_final_m"] < 0.01
    assert metrics["apex_error_max_m"] > 0.005  # the force really changed the apexes


def test_strong_downward_force_is_a_fall_not_a_crash():
    """A permanent downward force far beyond the limit ends in a fall reported in the
    metrics (fell, fall time), never in an exception."""
    config = make_config(
        "flat", duration=3.0, forces=[ForceIntervalConfig(0.5, 1e9, [0.0, 0.0, -5000.0])]
    )
    result = run_experiment(POINTMASS_RUN, config, html=False, progress=False)
    assert result.completed and result.metrics["fell"] is True
    assert result.log.fall_time is not None and 0.5 < result.log.fall_time < 3.0
    assert result.metrics["fall_time_s"] == result.log.fall_time


def test_down_force_search_runs_the_strongest_survived_force():
    """``down_force.search``: the bisection brackets the fatal force, the run written is
    the one at the strongest survived force, and the search's figures are merged into its
    metrics."""
    config = make_config("max-down-force", duration=1.5,
                         down_force={"start": 0.3, "bracket": [0.0, 1000.0], "tolerance": 500.0})
    result = run_experiment(POINTMASS_RUN, config, html=False, progress=False)
    m = result.metrics
    trials = m["down_force_trials"]
    assert [t["force_n"] for t in trials] == [-1000.0, -500.0]
    assert trials[0]["fell"] and not trials[1]["fell"]
    assert m["max_down_force_n"] == -500.0 and m["first_fatal_down_force_n"] == -1000.0
    assert result.config.down_force.force == 500.0 and not result.config.down_force.search
    assert m["fell"] is False and m["force_start_s"] == 0.3
    assert m["wall_time_total_s"] >= m["wall_time_search_s"] > 0.0


@pytest.mark.parametrize(
    "overrides, match",
    [
        ({"stance_time": -0.2}, "stance_time=-0.2"),
        ({"terminal": "halt"}, "terminal='halt'"),
        ({"course": "moon"}, "course='moon'"),
        ({"apex_height": 0.5}, "apex_height=0.5"),
        ({"speed": float("nan")}, "speed=nan"),
        ({"mass": "50"}, "mass='50'"),
        ({"down_force": {"bracket": [10.0, 5.0]}}, "down_force.bracket"),
    ],
)
def test_bad_scenario_fields_raise(overrides, match):
    """Bad scenario values raise ConfigError naming field and value."""
    with pytest.raises(ConfigError, match=match):
        make_config("flat", **overrides)


def test_unknown_scenario_and_misplaced_option_raise():
    """An unknown scenario name and ``lateral_force`` outside the stones raise ConfigError."""
    with pytest.raises(ConfigError, match="scenario='moon'"):
        make_config("moon")
    with pytest.raises(ConfigError, match="lateral_force"):
        make_config("flat", lateral_force=3.0)
    assert make_config("stones", lateral_force=3.0).force_intervals()[0].force[1] == 3.0
    assert {
        "perturb-x",
        "perturb-y",
        "perturb-z",
        "stones",
        "focus",
        "turn",
        "max-down-force",
    } <= set(POINTMASS_RUN.presets())


@pytest.mark.slow
@pytest.mark.parametrize("name", ["perturb-x", "perturb-y", "perturb-z"])
def test_fig_6_10_perturbations_return_to_the_limit_cycle(name):
    """Fig. 6.10: 4 s unperturbed, 4 s of -50 N along one axis, 4 s unperturbed: no fall;
    4 s after the force the touch-down state is back on the unperturbed limit cycle
    (position within 5 mm, velocity within 1 cm/s)."""
    metrics = _metrics(make_config(name))
    assert metrics["fell"] is False
    assert metrics["residual_error_4s_after_force"] < 0.005
    assert metrics["residual_velocity_error_4s_after_force"] < 0.01
    assert metrics["foothold_error_unperturbed_max_m"] < 0.01


@pytest.mark.slow
def test_fig_6_11_stones_land_within_a_centimetre_of_every_target():
    """Fig. 6.11 without the force: over 10 s of stones whose heights change every step,
    every foothold is within 1 cm of its target and every apex within 1 mm of its own
    (the stance keeps the flight plan's profile, timed from its predicted touch-down)."""
    config = make_config("stones")
    assert config.stance_from_flight_plan
    metrics = _metrics(config)
    assert metrics["fell"] is False and metrics["steps_completed"] >= 18
    assert metrics["footholds_on_stones"] is True
    assert metrics["foothold_error_max_m"] <= 0.01
    assert metrics["apex_error_max_m"] <= 0.001


@pytest.mark.slow
def test_fig_6_11_stones_with_lateral_force_recover_in_one_step():
    """Fig. 6.11: a 3 N lateral force on the stepping stones; one step after it ends the
    foothold is back within 1 cm of its target; every foothold lands on its stone."""
    metrics = _metrics(make_config("stones", lateral_force=3.0))
    assert metrics["fell"] is False
    assert metrics["footholds_on_stones"] is True
    assert metrics["foothold_error_one_step_after_force_m"] < 0.01


@pytest.mark.slow
def test_fig_6_7_turns_never_cross_the_legs():
    """Sharp turns with cross-over avoidance: each stance foot lies on its own side of the
    other foot's swing line (the left foot passes the right one on its left)."""
    from loco_drake.experiments.pointmass_run.metrics import crossover_margins

    result = run_experiment(POINTMASS_RUN, make_config("turn"), html=False, progress=False)
    assert result.log.fall_time is None
    margins = crossover_margins(result.log.records)
    assert margins.size >= 15 and np.all(margins > 0.0)


@pytest.mark.slow
def test_terminal_constraints_compared():
    """Closed loop on flat ground: the periodic-gait terminal velocity misses the footholds
    by less than the spacing-based velocity terminal, which misses by less than the full
    stop; apexes stay within 1 mm for all three."""
    errors = {}
    for terminal in ("periodic", "velocity", "stop"):
        m = _metrics(make_config("flat", duration=4.0, terminal=terminal))
        assert m["fell"] is False and m["apex_error_max_m"] < 0.001
        errors[terminal] = m["foothold_error_max_m"]
    assert errors["periodic"] < 0.01 < errors["stop"]
    assert errors["periodic"] < errors["velocity"] < errors["stop"]
