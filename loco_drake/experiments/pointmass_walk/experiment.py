"""The point-mass walking experiment: config, diagram, integrator, metrics, plots, replay."""

from __future__ import annotations

from pydrake.systems.analysis import ApplySimulatorConfig, SimulatorConfig

from loco_drake.experiments.base import PointMassExperiment
from loco_drake.experiments.pointmass_walk import metrics as pm_metrics
from loco_drake.experiments.pointmass_walk.diagram import MakePointMassWalkDiagram
from loco_drake.experiments.pointmass_walk.plots import write_plots, write_replay
from loco_drake.experiments.pointmass_walk.scenario import PointMassWalkScenario

#: Between the 1 ms control updates the leg force changes only with the leg direction, so a
#: fixed-step second-order integrator at the control period is accurate and cheap.
SIMULATOR_CONFIG = SimulatorConfig(integration_scheme="runge_kutta2", max_step_size=1e-3)


class PointMassWalkExperiment(PointMassExperiment):
    """DCM walking of a point mass on point feet with step adjustment and leaning."""

    name = "pointmass-walk"
    command = "pointmass walk"
    config_type = PointMassWalkScenario
    summary = "DCM walking of a point mass on point feet (§5.4.1)"
    diagram_preset = "crater"

    def build(self, config, meshcat=None):
        return MakePointMassWalkDiagram(config)

    def end_time(self, config, built) -> float:
        return float(config.end_time)

    def configure_simulator(self, config, built, simulator) -> None:
        ApplySimulatorConfig(SIMULATOR_CONFIG, simulator)

    def collect(self, config, built, root_context):
        return pm_metrics.collect_log(built, root_context)

    def metrics(self, config, built, log, root_context) -> dict:
        return pm_metrics.compute_metrics(config, built, log)

    def plots(self, out, config, built, log, metrics) -> list:
        return write_plots(out, config, built, log)

    def write_replay(self, path, config, built, log, meshcat):
        return write_replay(path, built, log)


POINTMASS_WALK = PointMassWalkExperiment()
