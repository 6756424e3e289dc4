"""Simulate a point-mass running scenario; metrics, plots, replay and signal log.

``run_scenario(scenario, out_dir, html, progress) -> metrics`` is the entry point (the
``max-down-force`` scenario runs a bisection of such simulations). The per-scenario figures
are computed in :mod:`loco_drake.scenarios.pointmass_run_metrics`, the plots in
:mod:`loco_drake.scenarios.pointmass_run_plots`.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus

from loco_drake.running.run_memory import RunMemory
from loco_drake.scenarios.output import ProgressBar, save_signal_log, timing_metrics, write_metrics
from loco_drake.scenarios.pointmass_run import (
    MakePointMassRunDiagram,
    PointMassRunDiagram,
    PointMassRunScenario,
)
from loco_drake.scenarios.pointmass_run_metrics import compute_metrics, down_force_search


@dataclass
class RunLog:
    """Logged signals of a run, sampled at the same times ``t`` (T,)."""

    t: np.ndarray
    com: np.ndarray
    com_velocity: np.ndarray
    leg_force_desired: np.ndarray
    leg_forces: np.ndarray
    feet: np.ndarray
    contact: np.ndarray
    aim_points: np.ndarray
    targets: np.ndarray
    phase: np.ndarray
    diagnostics: np.ndarray
    external_force: np.ndarray

    def arrays(self) -> dict:
        """The signals as a dict of arrays (for ``save_signal_log``)."""
        return dict(self.__dict__)


@dataclass
class RunResult:
    """Everything a run produced."""

    scenario: PointMassRunScenario
    built: PointMassRunDiagram
    log: RunLog
    memory: RunMemory
    fall_time: float | None
    wall_time: float

    @property
    def records(self) -> list:
        """One :class:`~loco_drake.running.run_memory.StanceRecord` per touch-down."""
        return list(self.memory.records)


def simulate(scenario: PointMassRunScenario, progress: bool = False) -> RunResult:
    """Simulate ``scenario`` until its duration or a fall (CoM less than
    ``scenario.fall_height`` above the floor of the current stance target)."""
    built = MakePointMassRunDiagram(scenario)
    simulator = Simulator(built.diagram)
    root = simulator.get_mutable_context()
    plant_context = built.plant.GetMyContextFromRoot(root)
    planner_context = built.planner.GetMyContextFromRoot(root)
    fall = []

    def monitor(context):
        z = plant_context.get_continuous_state_vector().GetAtIndex(2)
        targets = built.planner.memory(planner_context).targets
        floor = targets[0, 2] if targets is not None else 0.0
        if z - floor < scenario.fall_height:
            fall.append(context.get_time())
            return EventStatus.ReachedTermination(built.diagram, "fell")
        return EventStatus.DidNothing()

    simulator.set_monitor(monitor)
    simulator.Initialize()
    end = scenario.duration
    start = time.perf_counter()
    with ProgressBar(end, f"pointmass run {scenario.name}") if progress else _Null() as bar:
        t = 0.0
        while t < end and not fall:
            t = min(t + end / 100.0, end)
            simulator.AdvanceTo(t)
            bar.update(simulator.get_context().get_time())
    wall = time.perf_counter() - start
    context = simulator.get_context()
    log = _read_log(built, context)
    memory = built.planner.memory(built.planner.GetMyContextFromRoot(context))
    return RunResult(scenario, built, log, memory, fall[0] if fall else None, wall)


class _Null:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return None

    def update(self, value):
        return None


def _read_log(built: PointMassRunDiagram, context) -> RunLog:
    logs = {k: v.FindLog(context) for k, v in built.logs.items()}
    t = logs["state"].sample_times()
    n = len(t)

    def data(name):
        return logs[name].data().T[:n]

    state = data("state")
    return RunLog(
        t=t,
        com=state[:, :3],
        com_velocity=state[:, 3:],
        leg_force_desired=data("leg_force_desired"),
        leg_forces=data("leg_forces"),
        feet=data("foot_positions"),
        contact=data("contact"),
        aim_points=data("aim_points"),
        targets=data("targets"),
        phase=data("phase")[:, 0],
        diagnostics=data("diagnostics"),
        external_force=data("external_force"),
    )


def run_scenario(
    scenario: PointMassRunScenario, out_dir=None, html: bool = True, progress: bool = True
) -> dict:
    """Simulate ``scenario``; write metrics, plots, replay and log into ``out_dir``.

    For the ``max-down-force`` scenario (``scenario.down_force_search``) a bisection over
    the permanent downward force is run and the metrics of the strongest survived run are
    returned with ``max_down_force_n`` and the trials.

    Returns:
        The metrics dict (also written to ``out_dir/metrics.json`` when ``out_dir`` is given).
    """
    search = None
    if scenario.down_force_search:
        search, scenario = down_force_search(scenario, lambda s: simulate(s, False))
    result = simulate(scenario, progress)
    metrics = compute_metrics(result)
    if search is not None:
        metrics.update(search)
        metrics["wall_time_total_s"] = search["wall_time_search_s"] + result.wall_time
    metrics.update(
        timing_metrics(float(result.log.t[-1]) if len(result.log.t) else 0.0, result.wall_time)
    )
    if out_dir is not None:
        metrics["artifacts"] = write_artifacts(Path(out_dir), result, metrics, html)
        write_metrics(Path(out_dir) / "metrics.json", metrics)
    return metrics


def write_artifacts(out: Path, result: RunResult, metrics: dict, html: bool) -> dict:
    """Plots in the thesis' style, signal log and the Meshcat replay."""
    from loco_drake.scenarios import pointmass_run_plots as plots

    out.mkdir(parents=True, exist_ok=True)
    written = plots.write_plots(out, result, metrics)
    log = result.log
    records = result.records
    executed = np.array([r.foothold for r in records]).reshape(-1, 3)
    targets = np.array([r.target for r in records]).reshape(-1, 3)
    extra = {
        "footholds_executed": executed,
        "footholds_target": targets,
        "touchdown_times": np.array([r.time for r in records]),
    }
    artifacts = {
        "plots": [Path(p).name for p in written],
        "log": save_signal_log(out / "log.npz", **log.arrays(), **extra).name,
    }
    if html and len(log.t) > 1:
        from loco_drake.systems.pointmass_meshcat import write_pointmass_replay

        write_pointmass_replay(
            out / "replay.html",
            result.built.terrain,
            log.t,
            log.com,
            log.feet,
            log.contact,
            footholds_planned=targets,
            footholds_adjusted=executed,
        )
        artifacts["html"] = "replay.html"
    else:
        artifacts["html"] = None
    return artifacts


def with_down_force(scenario: PointMassRunScenario, force: float) -> PointMassRunScenario:
    """``scenario`` with a permanent downward force ``force`` [N] (> 0 pushes down) from
    ``scenario.down_force_start``."""
    from loco_drake.systems.perturbations import ForceInterval

    interval = ForceInterval(scenario.down_force_start, 1e9, [0.0, 0.0, -float(force)])
    return dataclasses.replace(
        scenario, forces=[*scenario.forces, interval], down_force_search=False
    )
