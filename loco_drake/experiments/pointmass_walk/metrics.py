"""Simulate a point-mass walking scenario; metrics, plots, replay and signal log."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig

from loco_drake.scenarios.output import (
    fall_detected,
    save_signal_log,
    simulate_with_progress,
    timing_metrics,
    write_metrics,
)
from loco_drake.scenarios.pointmass_walk import (
    MakePointMassWalkDiagram,
    PointMassWalkScenario,
)

#: CoM height above the ground [m] under which the point mass counts as fallen.
FALL_HEIGHT = 0.35

#: Between the 1 ms control updates the leg force changes only with the leg direction, so a
#: fixed-step second-order integrator at the control period is accurate and cheap.
SIMULATOR_CONFIG = SimulatorConfig(integration_scheme="runge_kutta2", max_step_size=1e-3)


@dataclass
class WalkLog:
    """Logged signals of a run, sampled at the same times ``t`` (T,)."""

    t: np.ndarray
    com: np.ndarray
    com_velocity: np.ndarray
    dcm: np.ndarray
    dcm_reference: np.ndarray
    vrp_reference: np.ndarray
    ecmp_desired: np.ndarray
    ecmp_feasible: np.ndarray
    feet: np.ndarray
    contact: np.ndarray
    step_index: np.ndarray
    external_force: np.ndarray
    perturbation_estimate: np.ndarray | None

    def arrays(self) -> dict:
        """The signals as a dict of arrays (for ``save_signal_log``)."""
        out = {k: v for k, v in self.__dict__.items() if v is not None}
        return out


def simulate(scenario: PointMassWalkScenario, progress: bool = True):
    """Run ``scenario``; return ``(built, log, executed_footholds, wall_time_s)``."""
    built = MakePointMassWalkDiagram(scenario)
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(SIMULATOR_CONFIG, simulator)
    simulator.Initialize()
    end = scenario.end_time
    if progress:
        wall = simulate_with_progress(simulator, end, f"pointmass walk {scenario.name}")
    else:
        import time

        start = time.perf_counter()
        simulator.AdvanceTo(end)
        wall = time.perf_counter() - start
    context = simulator.get_context()
    logs = {k: v.FindLog(context)
            for k, v in built.logs.items()}
    t = logs["state"].sample_times()
    state = logs["state"].data().T

    def data(name):
        values = logs[name].data().T
        return values[: len(t)]

    log = WalkLog(
        t=t, com=state[:, :3], com_velocity=state[:, 3:],
        dcm=data("dcm"), dcm_reference=data("dcm_reference"),
        vrp_reference=data("vrp_reference"), ecmp_desired=data("ecmp_desired"),
        ecmp_feasible=data("ecmp_feasible"), feet=data("foot_positions"),
        contact=data("contact"), step_index=data("step_index")[:, 0],
        external_force=data("external_force"),
        perturbation_estimate=data("perturbation_estimate") if "perturbation_estimate" in logs
        else None,
    )
    planner_context = built.planner.GetMyContextFromRoot(context)
    executed = built.planner.executed_footholds(planner_context)
    return built, log, executed, wall


def compute_metrics(scenario, built, log: WalkLog, executed: np.ndarray) -> dict:
    """The CONTRACT metrics that apply to point-mass walking, plus scenario figures."""
    plan = built.plan
    height = log.com[:, 2] - built.terrain.height(log.com[:, 0], log.com[:, 1])
    fell, fall_time = fall_detected(log.t, height, FALL_HEIGHT)
    completed = int(np.max(log.step_index)) if len(log.step_index) else 0
    touched = min(completed, plan.num_steps - 1)
    errors = np.linalg.norm(executed[1 : touched + 1] - plan.footholds[1 : touched + 1], axis=1)
    dcm_err = np.linalg.norm(log.dcm - log.dcm_reference, axis=1)
    stance = np.where(log.contact[:, :1] > 0.5, log.feet[:, :3], log.feet[:, 3:])
    ecmp_offset = np.linalg.norm(log.ecmp_desired - stance, axis=1)
    metrics = {
        "command": "pointmass walk",
        "scenario": scenario.name,
        "robot": "pointmass",
        "fell": fell,
        "fall_time_s": fall_time,
        "steps_completed": completed,
        "steps_planned": plan.num_steps - 1,
        "dcm_error_rms_m": float(np.sqrt(np.mean(dcm_err**2))),
        "dcm_error_max_m": float(np.max(dcm_err)),
        "foothold_error_max_m": float(np.max(errors)) if errors.size else 0.0,
        "foothold_error_final_m": float(np.max(errors[-4:])) if errors.size else 0.0,
        "ecmp_offset_max_m": float(np.max(ecmp_offset)),
        "observer": scenario.observer,
    }
    if scenario.forces:
        first = min(f.start for f in scenario.forces)
        last = max(f.end for f in scenario.forces)
        during = (log.t >= first) & (log.t < last)
        metrics["ecmp_offset_during_force_rms_m"] = float(
            np.sqrt(np.mean(ecmp_offset[during] ** 2)))
        if log.perturbation_estimate is not None:
            i = int(np.searchsorted(log.t, first + 1.0))
            i = min(i, len(log.t) - 1)
            metrics["observer_force_error_n"] = float(np.linalg.norm(
                log.perturbation_estimate[i] - log.external_force[i]))
    return metrics


def run_scenario(scenario: PointMassWalkScenario, out_dir=None, html: bool = True,
                 progress: bool = True) -> dict:
    """Simulate ``scenario``; write metrics, plots, replay and log into ``out_dir``.

    Returns:
        The metrics dict (also written to ``out_dir/metrics.json`` when ``out_dir`` is given).
    """
    built, log, executed, wall = simulate(scenario, progress)
    metrics = compute_metrics(scenario, built, log, executed)
    metrics.update(timing_metrics(float(log.t[-1]) if len(log.t) else 0.0, wall))
    if out_dir is not None:
        metrics["artifacts"] = write_artifacts(Path(out_dir), scenario, built, log, executed,
                                               html)
        write_metrics(Path(out_dir) / "metrics.json", metrics)
    return metrics


def write_artifacts(out: Path, scenario, built, log: WalkLog, executed, html: bool) -> dict:
    """Plots (Fig. 5.11 and Figs. 5.9/5.10 styles), signal log and the replay."""
    from loco_drake import plotting

    out.mkdir(parents=True, exist_ok=True)
    shaded = [(f.start, f.end) for f in scenario.forces]
    shaded += [(p.time, p.time + 0.05) for p in scenario.pushes]
    stance = np.where(log.contact[:, :1] > 0.5, log.feet[:, :3], log.feet[:, 3:])
    plots = [
        plotting.plot_dcm_ecmp_tracking(
            out / "dcm_ecmp_tracking.png", log.t, log.dcm_reference, log.dcm, stance,
            log.ecmp_feasible, shaded_intervals=shaded,
            title=f"point-mass walking: {scenario.name}"),
        plotting.plot_pointmass_3d(
            out / "walk_3d.png", built.terrain, log.com, log.dcm, built.plan.footholds,
            executed),
    ]
    if log.perturbation_estimate is not None and scenario.forces:
        plots.append(plotting.plot_signals(
            out / "observer.png", log.t,
            {"applied y": log.external_force[:, 1], "estimate y": log.perturbation_estimate[:, 1],
             "applied z": log.external_force[:, 2], "estimate z": log.perturbation_estimate[:, 2]},
            ylabel="force [N]", shaded_intervals=shaded))
    artifacts = {"plots": [str(Path(p).name) for p in plots],
                 "log": str(save_signal_log(out / "log.npz", **log.arrays()).name)}
    if html:
        from loco_drake.systems.pointmass_meshcat import write_pointmass_replay

        write_pointmass_replay(out / "replay.html", built.terrain, log.t, log.com, log.feet,
                               log.contact, footholds_planned=built.plan.footholds,
                               footholds_adjusted=executed, dcm=log.dcm)
        artifacts["html"] = "replay.html"
    else:
        artifacts["html"] = None
    return artifacts
