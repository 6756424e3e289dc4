"""The standing experiment's log and metrics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from loco_drake.experiments.logs import read_logs
from loco_drake.experiments.metrics import (
    controller_metrics,
    fall_detected,
    task_residual_metrics,
)


@dataclass
class StandLog:
    """Signals of a run sampled at the times ``t`` (T,)."""

    t: np.ndarray
    state: np.ndarray
    com: np.ndarray
    com_velocity: np.ndarray
    dcm: np.ndarray
    com_reference: np.ndarray
    force_desired: np.ndarray
    foot_wrenches: np.ndarray
    actuation: np.ndarray
    qp_success: np.ndarray
    qp_task_residuals: np.ndarray
    push: np.ndarray

    def arrays(self) -> dict:
        """The signals as a dict (for ``save_signal_log``)."""
        return dict(self.__dict__)


def collect_log(built, root_context) -> StandLog:
    """The logged signals of ``built`` at ``root_context``."""
    t, rows = read_logs(built.logs, root_context)
    com_dcm = rows("com_dcm")
    return StandLog(
        t=t, state=rows("state"), com=com_dcm[:, 0:3], com_velocity=com_dcm[:, 3:6],
        dcm=com_dcm[:, 6:9], com_reference=np.tile(built.com_reference, (t.size, 1)),
        force_desired=rows("force_desired"), foot_wrenches=rows("foot_wrenches"),
        actuation=rows("actuation"), qp_success=rows("qp_diagnostics")[:, 0],
        qp_task_residuals=rows("qp_task_residuals"), push=rows("push"))


def compute_metrics(scenario, built, log: StandLog, root_context) -> dict:
    """The CONTRACT metrics of a standing run plus its own figures."""
    fell, fall_time = fall_detected(log.t, log.com[:, 2], scenario.fall_height)
    kernel = built.controller.kernel
    error = log.com[-1] - built.com_reference
    dcm_err = np.linalg.norm(log.dcm - built.com_reference, axis=1)
    limits = kernel.model.torque_limits
    push = scenario.push
    return {
        "fell": fell,
        "fall_time_s": fall_time,
        "steps_completed": 0,
        "dcm_error_rms_m": float(np.sqrt(np.mean(dcm_err**2))),
        "dcm_error_max_m": float(np.max(dcm_err)),
        "com_error_end_m": float(np.linalg.norm(error)),
        "com_error_end_xyz_m": error.tolist(),
        **controller_metrics(built.controller, root_context, scenario.wbc.solver),
        "qp_task_residuals": task_residual_metrics(
            log.qp_task_residuals, np.ones((log.t.size, 2)),
            None if fall_time is None else log.t <= fall_time),
        "controller_rate_hz": 1.0 / scenario.simulation.controller_period,
        "torque_ratio_max": float(np.max(np.abs(log.actuation) / limits)) if log.t.size else 0,
        "push": {"force_n": push.force, "direction": push.direction,
                 "duration_s": push.duration, "start_s": push.start},
    }
