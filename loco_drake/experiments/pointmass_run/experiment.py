"""The point-mass running experiment (thesis §6.8.1): config, diagram, fall rule, metrics,
plots, the replay drawn from the log and the ``max-down-force`` bisection.

The fall rule is a monitor of the simulator: the run ends when the CoM is less than
``fall_height`` above the floor of the current stance target. With ``down_force.search``
:meth:`PointMassRunExperiment.prepare` bisects the strongest permanent downward force
survived (:func:`~loco_drake.experiments.search.bisect_boundary`), and the run simulated
and written is the one at that force, with the search's figures in its metrics.
"""

from __future__ import annotations

import dataclasses
import time

from loco_drake.experiments.base import PointMassExperiment, run_experiment
from loco_drake.experiments.pointmass_run import metrics as pm_metrics
from loco_drake.experiments.pointmass_run.diagram import MakePointMassRunDiagram
from loco_drake.experiments.pointmass_run.plots import write_plots
from loco_drake.experiments.pointmass_run.scenario import PointMassRunScenario
from loco_drake.experiments.search import SearchResult, bisect_boundary

#: Largest downward force [N] the bisection tries (it stops doubling there).
MAX_DOWN_FORCE = 1e5


class PointMassRunExperiment(PointMassExperiment):
    """BID running of a point mass on point feet (joystick or stepping stones)."""

    name = "pointmass-run"
    command = "pointmass run"
    config_type = PointMassRunScenario
    summary = "BID running of a point mass on point feet (§6.8.1)"
    diagram_preset = "perturb-x"

    def prepare(self, config):
        """With ``down_force.search``: bisect the strongest downward force survived; return
        the config at that force and the search's figures (``max_down_force_n``,
        ``first_fatal_down_force_n`` [N, negative: downward], ``down_force_trials``,
        ``wall_time_search_s``)."""
        if not config.down_force.search:
            return config, {}
        start = time.perf_counter()
        trials = []
        found = self.largest_down_force(config, trials)
        figures = {
            "max_down_force_n": -found.survived,
            "first_fatal_down_force_n": None if found.failed is None else -found.failed,
            "down_force_trials": trials,
            "wall_time_search_s": time.perf_counter() - start,
        }
        return with_down_force(config, found.survived), figures

    def largest_down_force(self, config, trials: list | None = None) -> SearchResult:
        """Bisect the strongest permanent downward force [N] from ``down_force.start``
        survived (thesis: 750 N); the bracket ``down_force.bracket``'s upper end is doubled
        while survived. Each trial is appended to ``trials`` as a dict (``force_n``
        negative, ``fell``: not survived, ``fall_time_s``, ``safeguard_count``)."""
        trials = [] if trials is None else trials
        low, high = config.down_force.bracket

        def survives(force: float) -> bool:
            result = run_experiment(self, with_down_force(config, force), html=False,
                                    progress=False)
            metrics = result.metrics
            ok = result.completed and not metrics["fell"]
            trial = {"force_n": -force, "fell": not ok, "fall_time_s": metrics.get("fall_time_s"),
                     "safeguard_count": metrics.get("safeguard_count")}
            if not result.completed:
                trial["failure"] = result.failure
            trials.append(trial)
            return ok

        return bisect_boundary(survives, "down_force_n", low, high,
                               config.down_force.tolerance,
                               max_value=max(MAX_DOWN_FORCE, high), check_low=False)

    def build(self, config, meshcat=None):
        return MakePointMassRunDiagram(config)

    def configure_simulator(self, config, built, simulator) -> None:
        """The fall rule as a monitor: terminate when the CoM is less than ``fall_height``
        above the floor of the current stance target (the time goes to
        ``built.fall_times``)."""
        from pydrake.systems.framework import EventStatus

        root = simulator.get_context()
        plant_context = built.plant.GetMyContextFromRoot(root)
        planner_context = built.planner.GetMyContextFromRoot(root)

        def monitor(context):
            z = plant_context.get_continuous_state_vector().GetAtIndex(2)
            targets = built.planner.memory(planner_context).targets
            floor = targets[0, 2] if targets is not None else 0.0
            if z - floor < config.fall_height:
                built.fall_times.append(context.get_time())
                return EventStatus.ReachedTermination(built.diagram, "fell")
            return EventStatus.DidNothing()

        simulator.set_monitor(monitor)

    def collect(self, config, built, root_context):
        return pm_metrics.collect_log(built, root_context)

    def metrics(self, config, built, log, root_context) -> dict:
        return pm_metrics.compute_metrics(config, built, log)

    def plots(self, out, config, built, log, metrics) -> list:
        return write_plots(out, config, built, log)

    def write_replay(self, path, config, built, log, meshcat):
        """The replay drawn from the log: CoM, feet and the planned and executed
        footholds over the terrain."""
        from loco_drake.systems.pointmass_meshcat import write_pointmass_replay

        records = log.records
        return write_pointmass_replay(
            path, built.terrain, log.t, log.com, log.feet, log.contact,
            footholds_planned=pm_metrics.footholds(records, "target"),
            footholds_adjusted=pm_metrics.footholds(records, "foothold"))


def with_down_force(config: PointMassRunScenario, force: float) -> PointMassRunScenario:
    """``config`` with a permanent downward force ``force`` [N] (> 0 pushes down) from
    ``config.down_force.start``, without the search."""
    down = dataclasses.replace(config.down_force, force=float(force), search=False)
    return dataclasses.replace(config, down_force=down)


POINTMASS_RUN = PointMassRunExperiment()
