"""The whole-body running experiment: config, diagram, fall check, metrics and plots."""

from __future__ import annotations

from loco_drake.experiments.base import Experiment
from loco_drake.experiments.run import metrics as run_metrics
from loco_drake.experiments.run.diagram import MakeRunningDiagram
from loco_drake.experiments.run.plots import write_plots
from loco_drake.experiments.run.scenario import RunScenario, robot_defaults
from loco_drake.experiments.walk_run_walk.diagram import MakeWalkRunWalkDiagram
from loco_drake.robots.config import load_robot_config

#: Index of the floating base's z in the robot's positions ``[qw qx qy qz x y z ...]``.
BASE_Z = 6


class RunExperiment(Experiment):
    """Whole-body BID running (and walk → run → walk with ``walk_run_walk.walk_steps``).

    The run stops early once the floating base is below half the fall height (checked
    every 0.25 s of simulated time).
    """

    name = "run"
    command = "run"
    config_type = RunScenario
    summary = ("whole-body BID running of the humanoid (walk → run → walk with "
               "walk_run_walk.walk_steps)")
    check_interval = 0.25

    def prepare(self, config):
        """The config with its fall height set from the robot
        (:func:`~loco_drake.experiments.run.scenario.robot_defaults`)."""
        return robot_defaults(config, load_robot_config(config.robot)), {}

    def build(self, config, meshcat=None):
        if config.walk_run_walk.walk_steps:
            return MakeWalkRunWalkDiagram(config, meshcat)
        return MakeRunningDiagram(config, meshcat)

    def should_stop(self, config, built, root_context) -> bool:
        plant_context = built.plant.GetMyContextFromRoot(root_context)
        q = built.plant.GetPositions(plant_context, built.robot_instance)
        return bool(q[BASE_Z] < 0.5 * config.fall_height)

    def collect(self, config, built, root_context):
        return run_metrics.collect_log(built, root_context)

    def metrics(self, config, built, log, root_context) -> dict:
        return run_metrics.compute_metrics(config, built, log, root_context)

    def plots(self, out, config, built, log, metrics) -> list:
        return write_plots(out, config, log)


RUN = RunExperiment()
