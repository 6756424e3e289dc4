"""The point-mass walking experiment's log and metrics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from loco_drake.experiments.logs import read_logs
from loco_drake.experiments.metrics import fall_detected

#: CoM height above the ground [m] under which the point mass counts as fallen.
FALL_HEIGHT = 0.35


@dataclass
class PointMassWalkLog:
    """Logged signals of a run, sampled at the same times ``t`` (T,), and the footholds
    the planner executed (K, 3) [m]."""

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
    executed: np.ndarray

    def arrays(self) -> dict:
        """The signals as a dict of arrays (for ``save_signal_log``; no footholds)."""
        return {k: v for k, v in self.__dict__.items() if v is not None and k != "executed"}

    @property
    def stance(self) -> np.ndarray:
        """[m] the stance foot's position (T, 3) (the left one in double support)."""
        return np.where(self.contact[:, :1] > 0.5, self.feet[:, :3], self.feet[:, 3:])


def collect_log(built, root_context) -> PointMassWalkLog:
    """The logged signals of ``built`` at ``root_context`` and the executed footholds."""
    t, rows = read_logs(built.logs, root_context)
    state = rows("state")
    executed = built.planner.executed_footholds(
        built.planner.GetMyContextFromRoot(root_context))
    return PointMassWalkLog(
        t=t, com=state[:, :3], com_velocity=state[:, 3:],
        dcm=rows("dcm"), dcm_reference=rows("dcm_reference"),
        vrp_reference=rows("vrp_reference"), ecmp_desired=rows("ecmp_desired"),
        ecmp_feasible=rows("ecmp_feasible"), feet=rows("foot_positions"),
        contact=rows("contact"), step_index=rows("step_index")[:, 0],
        external_force=rows("external_force"),
        perturbation_estimate=rows("perturbation_estimate"), executed=executed)


def compute_metrics(scenario, built, log: PointMassWalkLog) -> dict:
    """The CONTRACT metrics that apply to point-mass walking, plus scenario figures (the
    driver adds the shared keys and the timing)."""
    plan = built.plan
    height = log.com[:, 2] - built.terrain.height(log.com[:, 0], log.com[:, 1])
    fell, fall_time = fall_detected(log.t, height, FALL_HEIGHT)
    completed = int(np.max(log.step_index)) if len(log.step_index) else 0
    touched = min(completed, plan.num_steps - 1)
    errors = np.linalg.norm(log.executed[1 : touched + 1] - plan.footholds[1 : touched + 1],
                            axis=1)
    dcm_err = np.linalg.norm(log.dcm - log.dcm_reference, axis=1)
    ecmp_offset = np.linalg.norm(log.ecmp_desired - log.stance, axis=1)
    metrics = {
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
    metrics.update(_force_metrics(scenario, log, ecmp_offset))
    return metrics


def _force_metrics(scenario, log: PointMassWalkLog, ecmp_offset: np.ndarray) -> dict:
    """While the forces act: the eCMP offset from the stance foot (leaning) and the
    observer's error 1 s after the first force starts."""
    if not scenario.forces:
        return {}
    first = min(f.start for f in scenario.forces)
    last = max(f.end for f in scenario.forces)
    during = (log.t >= first) & (log.t < last)
    out = {"ecmp_offset_during_force_rms_m": float(np.sqrt(np.mean(ecmp_offset[during] ** 2)))}
    if log.perturbation_estimate is not None:
        i = min(int(np.searchsorted(log.t, first + 1.0)), len(log.t) - 1)
        out["observer_force_error_n"] = float(np.linalg.norm(
            log.perturbation_estimate[i] - log.external_force[i]))
    return out
