"""Point-mass BID running scenarios (thesis §6.8.1) in closed loop, and their outputs."""

import json

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.scenarios.pointmass_run import SCENARIOS, make_scenario
from loco_drake.scenarios.pointmass_run_run import run_scenario, simulate
from loco_drake.systems.perturbations import ForceInterval


def test_short_unperturbed_run_tracks_footholds_and_apexes(tmp_path):
    """Undisturbed at 2 m/s for 6+ strides: no fall, every foothold after the first within
    1 cm of its target, every apex within 1 mm, no safeguard or planner failure; the
    outputs are written."""
    metrics = run_scenario(
        make_scenario("flat", duration=3.6), tmp_path, html=False, progress=False
    )
    assert metrics["fell"] is False
    assert metrics["steps_completed"] >= 7
    assert metrics["foothold_error_max_m"] < 0.01
    assert metrics["apex_error_max_m"] < 0.001
    assert metrics["safeguard_count"] == 0 and metrics["planner_failures"] == 0
    written = json.loads((tmp_path / "metrics.json").read_text())
    assert written["scenario"] == "flat" and written["artifacts"]["html"] is None
    for plot in written["artifacts"]["plots"]:
        assert (tmp_path / plot).stat().st_size > 10_000
    log = np.load(tmp_path / "log.npz")
    assert log["footholds_executed"].shape == (metrics["steps_completed"], 3)


def test_short_vertical_perturbation_is_survived():
    """A -50 N vertical force for 1.5 s (short Fig. 6.10 protocol) is survived and the
    footholds are back on target within 1 cm by the end."""
    scenario = make_scenario(
        "perturb-z", duration=4.5, forces=[ForceInterval(1.0, 2.5, [0.0, 0.0, -50.0])]
    )
    metrics = run_scenario(scenario, None, html=False, progress=False)
    assert metrics["fell"] is False
    assert metrics["planner_failures"] == 0
    assert metrics["foothold_error_final_m"] < 0.01
    assert metrics["apex_error_max_m"] > 0.005  # the force really changed the apexes


def test_strong_downward_force_is_a_fall_not_a_crash():
    """A permanent downward force far beyond the limit ends in a fall reported in the
    metrics (fell, fall time), never in an exception."""
    scenario = make_scenario(
        "flat", duration=3.0, forces=[ForceInterval(0.5, 1e9, [0.0, 0.0, -5000.0])]
    )
    result = simulate(scenario)
    assert result.fall_time is not None and 0.5 < result.fall_time < 3.0


@pytest.mark.parametrize(
    "overrides, match",
    [
        ({"stance_time": -0.2}, "stance_time=-0.2"),
        ({"terminal": "halt"}, "terminal='halt'"),
        ({"course": "moon"}, "course='moon'"),
        ({"apex_height": 0.5}, "apex_height=0.5"),
    ],
)
def test_bad_scenario_fields_raise(overrides, match):
    """Bad scenario values raise ConfigError naming field and value."""
    with pytest.raises(ConfigError, match=match):
        make_scenario("flat", **overrides)


def test_unknown_scenario_and_misplaced_option_raise():
    """An unknown scenario name and ``lateral_force`` outside the stones raise ConfigError."""
    with pytest.raises(ConfigError, match="scenario='moon'"):
        make_scenario("moon")
    with pytest.raises(ConfigError, match="lateral_force"):
        make_scenario("flat", lateral_force=3.0)
    assert make_scenario("stones", lateral_force=3.0).forces[0].force[1] == 3.0
    assert {
        "perturb-x",
        "perturb-y",
        "perturb-z",
        "stones",
        "focus",
        "turn",
        "max-down-force",
    } <= set(SCENARIOS)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["perturb-x", "perturb-y", "perturb-z"])
def test_fig_6_10_perturbations_return_to_the_limit_cycle(name):
    """Fig. 6.10: 4 s unperturbed, 4 s of -50 N along one axis, 4 s unperturbed: no fall;
    4 s after the force the touch-down state is back on the unperturbed limit cycle
    (position within 5 mm, velocity within 1 cm/s)."""
    metrics = run_scenario(make_scenario(name), None, html=False, progress=False)
    assert metrics["fell"] is False
    assert metrics["residual_error_4s_after_force"] < 0.005
    assert metrics["residual_velocity_error_4s_after_force"] < 0.01
    assert metrics["foothold_error_unperturbed_max_m"] < 0.01


@pytest.mark.slow
def test_fig_6_11_stones_with_lateral_force_recover_in_one_step():
    """Fig. 6.11: a 3 N lateral force on the stepping stones; one step after it ends the
    foothold is back within 1 cm of its target; every foothold lands on its stone."""
    metrics = run_scenario(
        make_scenario("stones", lateral_force=3.0), None, html=False, progress=False
    )
    assert metrics["fell"] is False
    assert metrics["footholds_on_stones"] is True
    assert metrics["foothold_error_one_step_after_force_m"] < 0.01


@pytest.mark.slow
def test_fig_6_7_turns_never_cross_the_legs():
    """Sharp turns with cross-over avoidance: each stance foot lies on its own side of the
    other foot's swing line (the left foot passes the right one on its left)."""
    from loco_drake.scenarios.pointmass_run_metrics import crossover_margins

    result = simulate(make_scenario("turn"))
    assert result.fall_time is None
    margins = crossover_margins(result.records)
    assert margins.size >= 15 and np.all(margins > 0.0)


@pytest.mark.slow
def test_terminal_constraints_compared():
    """Closed loop on flat ground: the periodic-gait terminal velocity misses the footholds
    by less than the spacing-based velocity terminal, which misses by less than the full
    stop; apexes stay within 1 mm for all three."""
    errors = {}
    for terminal in ("periodic", "velocity", "stop"):
        m = run_scenario(
            make_scenario("flat", duration=4.0, terminal=terminal), None, html=False, progress=False
        )
        assert m["fell"] is False and m["apex_error_max_m"] < 0.001
        errors[terminal] = m["foothold_error_max_m"]
    assert errors["periodic"] < 0.01 < errors["stop"]
    assert errors["periodic"] < errors["velocity"] < errors["stop"]
