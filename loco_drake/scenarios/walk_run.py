"""Run a whole-body walking scenario: metrics, thesis-style plots, replay, signal log."""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator

from loco_drake.scenarios.output import (
    controller_metrics,
    fall_detected,
    replay_meshcat,
    simulate_with_progress,
    timing_metrics,
    write_run_outputs,
)
from loco_drake.scenarios.walk import MakeWalkingDiagram, WalkDiagram, WalkScenario
from loco_drake.walking.gait import touchdown_time


@dataclass
class WalkLog:
    """Signals of a run sampled at the times ``t`` (T,)."""

    t: np.ndarray
    state: np.ndarray
    com: np.ndarray
    com_velocity: np.ndarray
    dcm: np.ndarray
    dcm_reference: np.ndarray
    vrp_reference: np.ndarray
    ecmp_reference: np.ndarray
    com_force_desired: np.ndarray
    step_index: np.ndarray
    contact_state: np.ndarray
    foot_wrenches: np.ndarray
    actuation: np.ndarray
    qp_success: np.ndarray
    perturbation: np.ndarray
    perturbation_estimate: np.ndarray | None
    pelvis: np.ndarray
    soles: np.ndarray  # (T, 2, 3) left, right sole centres [m]

    def arrays(self) -> dict:
        """The signals as a dict (for ``save_signal_log``)."""
        return {k: v for k, v in self.__dict__.items() if v is not None}


def end_time(scenario: WalkScenario, built: WalkDiagram) -> float:
    """Simulated time [s]: the scenario's, or 1.5 s after the final stance begins."""
    if scenario.duration > 0:
        return scenario.duration
    return built.plan.step_start(built.plan.num_steps - 1) + 1.5


def simulate_walk(scenario: WalkScenario, meshcat=None, progress: bool = True):
    """Simulate ``scenario``; return ``(built, log, wall_time_s, root_context)``."""
    built = MakeWalkingDiagram(scenario, meshcat)
    simulator = Simulator(built.diagram)
    simulator.Initialize()
    end = end_time(scenario, built)
    if progress:
        wall = simulate_with_progress(simulator, end, f"walk {scenario.name}")
    else:
        start = time.perf_counter()
        simulator.AdvanceTo(end)
        wall = time.perf_counter() - start
    context = simulator.get_context()
    return built, _collect_log(built, context), wall, context


def _collect_log(built: WalkDiagram, root_context) -> WalkLog:
    data = {k: v.FindLog(root_context) for k, v in built.logs.items()}
    t = data["state"].sample_times()
    n = t.size

    def rows(name):
        return data[name].data().T[:n] if name in data else None

    state = rows("state")
    pelvis, soles = _kinematics(built, state)
    com_state = rows("com_state")
    return WalkLog(
        t=t, state=state, com=com_state[:, :3], com_velocity=com_state[:, 3:],
        dcm=rows("dcm"), dcm_reference=rows("dcm_reference"),
        vrp_reference=rows("vrp_reference"), ecmp_reference=rows("ecmp_reference"),
        com_force_desired=rows("com_force_desired"), step_index=rows("step_index")[:, 0],
        contact_state=rows("contact_state"), foot_wrenches=rows("foot_wrenches"),
        actuation=rows("actuation"), qp_success=rows("qp_diagnostics")[:, 0],
        perturbation=rows("perturbation"),
        perturbation_estimate=rows("perturbation_estimate"), pelvis=pelvis, soles=soles)


def _kinematics(built: WalkDiagram, state: np.ndarray):
    """Pelvis position and sole centres over the log, by forward kinematics."""
    plant, instance, robot = built.plant, built.robot_instance, built.robot_config
    context = plant.CreateDefaultContext()
    nq = plant.num_positions(instance)
    pelvis_body = plant.GetBodyByName(robot.pelvis_body, instance)
    frames = [plant.GetFrameByName(f, instance)
              for f in (robot.left_sole_frame, robot.right_sole_frame)]
    pelvis = np.empty((len(state), 3))
    soles = np.empty((len(state), 2, 3))
    for i, x in enumerate(state):
        plant.SetPositions(context, instance, x[:nq])
        pelvis[i] = plant.EvalBodyPoseInWorld(context, pelvis_body).translation()
        for j, frame in enumerate(frames):
            soles[i, j] = frame.CalcPoseInWorld(context).translation()
    return pelvis, soles


def _touchdown_errors(plan, log: WalkLog, executed: np.ndarray, t_end: float):
    """Per completed step: distance of the landed sole from its target and from the plan."""
    to_target, to_plan, completed = [], [], 0
    for k in range(2, plan.num_steps):
        t_land = touchdown_time(plan, k) + 0.1  # settled on the ground
        if t_land > t_end:
            break
        i = min(int(np.searchsorted(log.t, t_land)), len(log.t) - 1)
        side = 0 if plan.sides[k] == "left" else 1
        sole = log.soles[i, side]
        to_target.append(np.linalg.norm(sole - executed[k]))
        to_plan.append(np.linalg.norm(sole - plan.footholds[k]))
        completed += 1
    return np.array(to_target), np.array(to_plan), completed


def compute_metrics(scenario: WalkScenario, built: WalkDiagram, log: WalkLog, wall: float,
                    root_context) -> dict:
    """The CONTRACT metrics of a walking run plus its own figures."""
    ground = built.terrain.height(log.pelvis[:, 0], log.pelvis[:, 1])
    fell, fall_time = fall_detected(log.t, log.pelvis[:, 2] - ground, scenario.fall_height)
    t_end = fall_time if fell else float(log.t[-1])
    executed = built.planner.footholds(built.planner.GetMyContextFromRoot(root_context))
    plan = built.final_plan(root_context)
    to_target, to_plan, completed = _touchdown_errors(plan, log, executed, t_end)
    kernel = built.controller.kernel
    walking = log.t <= t_end
    dcm_err = np.linalg.norm(log.dcm - log.dcm_reference, axis=1)[walking]
    metrics = {
        "command": "walk",
        "scenario": scenario.name,
        "robot": built.robot_config.name,
        "fell": fell,
        "fall_time_s": fall_time,
        "steps_completed": completed,
        "steps_planned": plan.num_steps - 2,
        "dcm_error_rms_m": float(np.sqrt(np.mean(dcm_err**2))),
        "dcm_error_max_m": float(np.max(dcm_err)),
        "foothold_error_max_m": float(np.max(to_target)) if to_target.size else None,
        "foothold_deviation_from_plan_max_m": float(np.max(to_plan)) if to_plan.size else None,
        "final_pelvis_error_m": _final_pelvis_error(plan, log),
        **controller_metrics(built.controller, root_context, scenario.wbc.solver),
        "torque_ratio_max": float(np.max(np.abs(log.actuation) / kernel.model.torque_limits)),
    }
    metrics.update(_lean_metrics(scenario, log))
    metrics.update(timing_metrics(float(log.t[-1]), wall))
    return metrics


def _final_pelvis_error(plan, log: WalkLog) -> float:
    """Horizontal distance of the final pelvis from where the plan puts it [m].

    The plan ends at rest with the CoM over its final eCMP, the final stance point; the
    pelvis belongs where the initial stance puts it relative to that point: the initial
    pelvis offset from the initial stance point, rotated by the final feet's mean yaw.
    """
    start_mid = 0.5 * (log.soles[0, 0] + log.soles[0, 1])
    offset = log.pelvis[0, :2] - start_mid[:2]
    yaw = 0.5 * (plan.yaws[-1] + plan.yaws[-2])
    c, s = np.cos(yaw), np.sin(yaw)
    target = 0.5 * (plan.footholds[-1, :2] + plan.footholds[-2, :2])
    target = target + np.array([[c, -s], [s, c]]) @ offset
    return float(np.linalg.norm(log.pelvis[-1, :2] - target))


def _lean_metrics(scenario: WalkScenario, log: WalkLog) -> dict:
    """Observer error against the applied force and the lateral lean (Fig. 5.16)."""
    if scenario.lean_force <= 0:
        return {}
    out = {}
    ramp = (log.t >= scenario.lean_start + 1.0)
    applied = log.perturbation[:, 1]
    if log.perturbation_estimate is not None:
        err = np.abs(log.perturbation_estimate[:, 1] - applied)
        relative = err[ramp] / np.maximum(np.abs(applied[ramp]), 1e-9)
        out["observer_error_max_n"] = float(np.max(err[ramp]))
        out["observer_error_relative_max"] = float(np.max(relative))
        out["observer_error_relative_p95"] = float(np.percentile(relative, 95))
    feet_mid = 0.5 * (log.soles[:, 0, 1] + log.soles[:, 1, 1])
    held = log.t >= scenario.lean_start + scenario.lean_ramp
    lean = (log.com[:, 1] - feet_mid)
    out["lateral_lean_m"] = float(np.mean(lean[held])) if held.any() else float(lean[-1])
    return out


def write_plots(out: Path, scenario: WalkScenario, built: WalkDiagram, log: WalkLog) -> list:
    """Fig. 5.13 style DCM/eCMP tracking, Fig. 5.16 observer plot, contact forces."""
    from loco_drake import plotting

    shade = []
    if scenario.push_force > 0:
        shade.append((scenario.push_time, scenario.push_time + scenario.push_duration, "push"))
    if scenario.lean_force > 0:
        shade.append((scenario.lean_start, float(log.t[-1]), "lean force"))
    # eCMP of the QP's contact forces (5.33): x − (b²/m) F_contact
    contact_force = log.foot_wrenches[:, 3:6] + log.foot_wrenches[:, 9:12]
    ecmp = log.com - (built.dz_vrp / 9.81) * contact_force / _mass(built)
    paths = [plotting.plot_dcm_ecmp_tracking(
        out / "dcm_ecmp_tracking.png", log.t, log.dcm_reference, log.dcm, log.ecmp_reference,
        ecmp, shaded_intervals=shade, title=f"whole-body walking: {scenario.name}")]
    paths.append(plotting.plot_signals(
        out / "contact_forces.png", log.t,
        {"left foot F": log.foot_wrenches[:, 3:6], "right foot F": log.foot_wrenches[:, 9:12]},
        "force [N]", shade, title="QP contact forces per foot (world)"))
    if log.perturbation_estimate is not None and scenario.lean_force > 0:
        paths.append(plotting.plot_signals(
            out / "observer.png", log.t,
            {"applied y": log.perturbation[:, 1],
             "estimate y": log.perturbation_estimate[:, 1]},
            "force [N]", shade, title="disturbance observer (Fig. 5.16)"))
    return paths


def _mass(built: WalkDiagram) -> float:
    plant = built.plant
    return plant.CalcTotalMass(plant.CreateDefaultContext(), [built.robot_instance])


def run_walk(scenario: WalkScenario, out_dir=None, html: bool = True,
             progress: bool = True) -> dict:
    """Simulate ``scenario``; with ``out_dir`` write metrics, plots, replay and log.

    Returns:
        The metrics dict (CONTRACT keys plus the walking figures).
    """
    meshcat = replay_meshcat(html, out_dir)
    built, log, wall, context = simulate_walk(scenario, meshcat, progress)
    metrics = compute_metrics(scenario, built, log, wall, context)
    if out_dir is not None:
        write_run_outputs(out_dir, metrics, lambda out: write_plots(out, scenario, built, log),
                          log.arrays(), built.visualizer, meshcat)
    return metrics


def survives_push(scenario: WalkScenario, force: float, direction: str) -> bool:
    """True if the walk with a ``force`` [N] push along ``direction`` ends on its feet with
    every step completed."""
    run = dataclasses.replace(scenario, push_force=float(force), push_direction=direction)
    metrics = run_walk(run, None, html=False, progress=False)
    return (not metrics["fell"]) and metrics["steps_completed"] == metrics["steps_planned"]


def largest_survived_push(scenario: WalkScenario, direction: str, low: float = 0.0,
                          high: float = 600.0, tolerance: float = 10.0,
                          max_force: float = 2400.0) -> float:
    """Bisection [N] for the strongest ``push_duration`` push survived along ``direction``.

    ``high`` is doubled (up to ``max_force``) until a push there is not survived, so the
    result is bracketed; returns ``max_force`` if even that is survived.
    """
    if not survives_push(scenario, low, direction):
        return 0.0
    while survives_push(scenario, high, direction):
        if high >= max_force:
            return max_force
        low, high = high, min(2.0 * high, max_force)
    while high - low > tolerance:
        mid = 0.5 * (low + high)
        if survives_push(scenario, mid, direction):
            low = mid
        else:
            high = mid
    return low
