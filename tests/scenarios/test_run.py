"""Whole-body BID running: scenario validation, diagram contract, a short closed-loop run."""

import pytest

from loco_drake.errors import ConfigError, InfeasibleError
from loco_drake.scenarios.run import SCENARIOS, MakeRunningDiagram, RunScenario, make_scenario


def test_bad_speeds_name_the_limit():
    """A negative speed is a ConfigError naming the field; an unreachable one an
    InfeasibleError naming the gait-design limit."""
    with pytest.raises(ConfigError, match="speed=-1.0"):
        make_scenario("flat", speed=-1.0)
    with pytest.raises(InfeasibleError, match="max_stride"):
        make_scenario("flat", speed=40.0)
    with pytest.raises(ConfigError, match="torque_limits"):
        RunScenario(torque_limits="none")
    with pytest.raises(ConfigError, match="scenario"):
        make_scenario("moonwalk")
    with pytest.raises(ConfigError, match="reference_leash"):
        RunScenario(reference_leash=[0.1, -0.1])
    with pytest.raises(ConfigError, match="reference_leash"):
        RunScenario(reference_leash=[0.1])


def test_every_named_scenario_validates():
    """Each scenario in SCENARIOS builds a valid, feasible configuration."""
    for name in SCENARIOS:
        assert make_scenario(name).name == name


def test_planner_and_controller_have_no_direct_feedthrough():
    """The running planner and the QP controller publish from state only (no algebraic
    loop through the plant)."""
    built = MakeRunningDiagram(make_scenario("hop", duration=1.0))
    for system in (built.planner, built.controller):
        assert not system.HasAnyDirectFeedthrough(), system.get_name()


@pytest.mark.slow
def test_short_run_keeps_flight_phases_without_qp_failures():
    """A 4.5 s run (ramp to 2 m/s in 1.5 s, then steady; ≥ 8 strides, a stride being one
    stance plus its flight as in f_flight = T_f / (T_s + T_f)): no fall, no QP failure, at
    least 30 % of each steady stride in flight, steady speed near the target."""
    from loco_drake.scenarios.run_run import run_run

    scenario = make_scenario("flat", duration=4.5, ramp_time=1.5, torque_limits="off")
    metrics = run_run(scenario, None, html=False, progress=False)
    assert metrics["fell"] is False
    assert metrics["qp"]["failures"] == 0
    assert metrics["steps_completed"] >= 8
    assert metrics["strides_measured"] >= 3
    assert metrics["flight_fraction_min"] >= 0.3
    assert abs(metrics["speed_steady_mps"] - 2.0) < 0.2
    assert metrics["foothold_error_max_m"] < 0.05
