"""Leaning into a growing sideways force while walking (Figs. 5.14/5.16), closed loop."""

import pytest


@pytest.mark.slow
def test_lean_scenario_observer_follows_the_force_within_ten_percent():
    """The ``lean`` scenario (0 → 150 N sideways over 10 s while walking 20 steps): no fall,
    every step completed, no QP failure; from 1 s after the ramp starts the observer
    estimate stays within 10 % of the applied force at every logged sample (touch-down
    impacts included), and the robot leans into the force by at least half the static
    prediction b² F / m of the LIP (it leans against +y force towards -y)."""
    from loco_drake.experiments import run_experiment
    from loco_drake.experiments.walk.diagram import MakeWalkingDiagram
    from loco_drake.experiments.walk.experiment import WALK

    scenario = WALK.make_config("lean")
    built = MakeWalkingDiagram(scenario)
    mass = built.plant.CalcTotalMass(built.plant.CreateDefaultContext(), [built.robot_instance])
    static = built.dz_vrp / 9.81 * scenario.lean.force / mass  # b² F / m [m]
    m = run_experiment(WALK, scenario, html=False, progress=False).metrics
    assert m["fell"] is False
    assert m["steps_completed"] == m["steps_planned"]
    assert m["qp"]["failures"] == 0
    assert m["observer_error_relative_max"] <= 0.10
    assert m["observer_error_max_n"] <= 0.10 * scenario.lean.force
    assert -1.5 * static <= m["lateral_lean_m"] <= -0.5 * static
