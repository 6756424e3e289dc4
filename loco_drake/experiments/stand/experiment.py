"""The standing-balance experiment: config, diagram, metrics, plots and push search."""

from __future__ import annotations

import dataclasses

from loco_drake.experiments.base import Experiment, run_experiment
from loco_drake.experiments.search import SearchResult, bisect_boundary
from loco_drake.experiments.stand import metrics as stand_metrics
from loco_drake.experiments.stand.diagram import MakeStandDiagram
from loco_drake.experiments.stand.plots import write_plots
from loco_drake.experiments.stand.scenario import StandScenario, robot_defaults


class StandExperiment(Experiment):
    """Standing balance under the whole-body QP, with an optional torso push."""

    name = "stand"
    command = "stand"
    config_type = StandScenario
    summary = "standing balance under the whole-body QP, optional torso push"

    def default_preset(self) -> str:
        return "still"

    def prepare(self, config):
        """The config with its fall height set from the robot
        (:func:`~loco_drake.experiments.stand.scenario.robot_defaults`)."""
        from loco_drake.robots.config import load_robot_config

        return robot_defaults(config, load_robot_config(config.robot)), {}

    def build(self, config, meshcat=None):
        return MakeStandDiagram(config, meshcat)

    def collect(self, config, built, root_context):
        return stand_metrics.collect_log(built, root_context)

    def metrics(self, config, built, log, root_context) -> dict:
        return stand_metrics.compute_metrics(config, built, log, root_context)

    def plots(self, out, config, built, log, metrics) -> list:
        return write_plots(out, config, built, log)

    def survives_push(self, config, force: float) -> bool:
        """The run with a ``force`` [N] push completes standing without QP failures."""
        run = dataclasses.replace(config, push=dataclasses.replace(config.push,
                                                                   force=float(force)))
        metrics = run_experiment(self, run, html=False, progress=False).metrics
        return metrics["completed"] and not metrics["fell"] and metrics["qp"]["failures"] == 0

    def largest_survived_push(self, config, low: float = 0.0, high: float = 800.0,
                              tolerance: float = 5.0) -> SearchResult:
        """Bisect the strongest ``config.push`` survived (direction, start and duration of
        ``config.push``; ``high`` is doubled while survived)."""
        return bisect_boundary(lambda f: self.survives_push(config, f), "push_force_n", low,
                               high, tolerance, check_low=False)


STAND = StandExperiment()
