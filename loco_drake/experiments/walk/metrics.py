"""The walking experiment's log and metrics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from loco_drake.experiments.logs import read_logs
from loco_drake.experiments.metrics import (
    controller_metrics,
    fall_detected,
    task_residual_metrics,
)
from loco_drake.experiments.whole_body import pelvis_and_sole_positions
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
    qp_task_residuals: np.ndarray
    perturbation: np.ndarray
    perturbation_estimate: np.ndarray | None
    pelvis: np.ndarray
    soles: np.ndarray  # (T, 2, 3) left, right sole centres [m]

    def arrays(self) -> dict:
        """The signals as a dict (for ``save_signal_log``)."""
        return {k: v for k, v in self.__dict__.items() if v is not None}


def collect_log(built, root_context) -> WalkLog:
    """The logged signals of ``built`` at ``root_context``, with the pelvis and sole
    positions by forward kinematics."""
    t, rows = read_logs(built.logs, root_context)
    state = rows("state")
    pelvis, soles = pelvis_and_sole_positions(built, state)
    com_state = rows("com_state")
    return WalkLog(
        t=t, state=state, com=com_state[:, :3], com_velocity=com_state[:, 3:],
        dcm=rows("dcm"), dcm_reference=rows("dcm_reference"),
        vrp_reference=rows("vrp_reference"), ecmp_reference=rows("ecmp_reference"),
        com_force_desired=rows("com_force_desired"), step_index=rows("step_index")[:, 0],
        contact_state=rows("contact_state"), foot_wrenches=rows("foot_wrenches"),
        actuation=rows("actuation"), qp_success=rows("qp_diagnostics")[:, 0],
        qp_task_residuals=rows("qp_task_residuals"), perturbation=rows("perturbation"),
        perturbation_estimate=rows("perturbation_estimate"), pelvis=pelvis, soles=soles)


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


def compute_metrics(scenario, built, log: WalkLog, root_context) -> dict:
    """The CONTRACT metrics of a walking run plus its own figures (the driver adds the
    shared keys and the timing)."""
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
        "qp_task_residuals": task_residual_metrics(log.qp_task_residuals, log.contact_state,
                                                   walking),
        "torque_ratio_max": float(np.max(np.abs(log.actuation) / kernel.model.torque_limits)),
    }
    metrics.update(_lean_metrics(scenario, log))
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


def _lean_metrics(scenario, log: WalkLog) -> dict:
    """Observer error against the applied force and the lateral lean (Fig. 5.16)."""
    lean = scenario.lean
    if lean.force <= 0:
        return {}
    out = {}
    ramp = (log.t >= lean.start + 1.0)
    applied = log.perturbation[:, 1]
    if log.perturbation_estimate is not None:
        err = np.abs(log.perturbation_estimate[:, 1] - applied)
        relative = err[ramp] / np.maximum(np.abs(applied[ramp]), 1e-9)
        out["observer_error_max_n"] = float(np.max(err[ramp]))
        out["observer_error_relative_max"] = float(np.max(relative))
        out["observer_error_relative_p95"] = float(np.percentile(relative, 95))
    feet_mid = 0.5 * (log.soles[:, 0, 1] + log.soles[:, 1, 1])
    held = log.t >= lean.end
    lean = (log.com[:, 1] - feet_mid)
    out["lateral_lean_m"] = float(np.mean(lean[held])) if held.any() else float(lean[-1])
    return out
