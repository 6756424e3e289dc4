"""The whole-body walking experiment: config, diagram, metrics, plots and push search."""

from __future__ import annotations

import dataclasses

from loco_drake.experiments.base import Experiment, run_experiment
from loco_drake.experiments.model_errors import apply_model_errors
from loco_drake.experiments.search import SearchResult, bisect_boundary
from loco_drake.experiments.walk import metrics as walk_metrics
from loco_drake.experiments.walk.diagram import MakeWalkingDiagram
from loco_drake.experiments.walk.plots import write_plots
from loco_drake.experiments.walk.scenario import WalkScenario, robot_defaults

#: [s] the run goes on this long after the final stance begins (``duration`` 0).
SETTLE_TIME_S = 1.5


class WalkExperiment(Experiment):
    """Whole-body DCM walking: footstep plans, DCM planner, swing feet and the QP."""

    name = "walk"
    command = "walk"
    config_type = WalkScenario
    summary = "whole-body DCM walking of the humanoid under the QP"

    def build(self, config, meshcat=None):
        return MakeWalkingDiagram(config, meshcat)

    def prepare(self, config):
        """The config with its robot-relative lengths set from the robot
        (:func:`~loco_drake.experiments.walk.scenario.robot_defaults`)."""
        from loco_drake.robots.config import load_robot_config

        return robot_defaults(config, load_robot_config(config.robot)), {}

    def configure_simulator(self, config, built, simulator) -> None:
        """The model errors of ``config.errors`` in the simulation's Context."""
        apply_model_errors(built, config.errors, simulator.get_mutable_context())

    def end_time(self, config, built) -> float:
        """[s] ``config.duration``, or (0) :data:`SETTLE_TIME_S` after the final stance of
        the (initial) plan begins."""
        if config.duration > 0:
            return float(config.duration)
        return built.plan.step_start(built.plan.num_steps - 1) + SETTLE_TIME_S

    def collect(self, config, built, root_context):
        return walk_metrics.collect_log(built, root_context)

    def metrics(self, config, built, log, root_context) -> dict:
        return walk_metrics.compute_metrics(config, built, log, root_context)

    def plots(self, out, config, built, log, metrics) -> list:
        return write_plots(out, config, built, log)

    def survives_push(self, config, force: float, direction: str | None = None) -> bool:
        """The walk with a ``force`` [N] ``config.push`` along ``direction`` (default
        ``config.push.direction``) completes on its feet with every step completed."""
        push = dataclasses.replace(config.push, force=float(force),
                                   direction=direction or config.push.direction)
        metrics = run_experiment(self, dataclasses.replace(config, push=push), html=False,
                                 progress=False).metrics
        return (metrics["completed"] and not metrics["fell"]
                and metrics["steps_completed"] == metrics["steps_planned"])

    def largest_survived_push(self, config, direction: str | None = None, low: float = 0.0,
                              high: float = 600.0, tolerance: float = 10.0,
                              max_value: float = 2400.0) -> SearchResult:
        """Bisect the strongest ``config.push`` (start and duration of ``config.push``)
        survived along ``direction`` (default ``config.push.direction``) [N]: ``high`` is
        doubled up to ``max_value`` while survived; ``low`` not survived gives
        ``survived=None``."""
        return bisect_boundary(lambda f: self.survives_push(config, f, direction),
                               "push_force_n", low, high, tolerance, max_value,
                               check_low=True)


WALK = WalkExperiment()
