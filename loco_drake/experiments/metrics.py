"""Metric helpers shared by the experiments: falls, percentiles, timing, QP counters."""

from __future__ import annotations

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array


def fall_detected(times, height_above_ground, min_height: float) -> tuple[bool, float | None]:
    """Detect a fall: the first time the CoM height above ground drops below ``min_height``.

    Args:
        times: sample times [s], shape (T,).
        height_above_ground: CoM (or pelvis) height over the ground below it [m], shape (T,).
        min_height: height [m] under which the robot counts as fallen.

    Returns:
        ``(fell, fall_time_s)``; ``fall_time_s`` is None when it did not fall.
    """
    t = as_finite_array("times", times, (None,))
    h = np.asarray(height_above_ground, dtype=float).reshape(-1)
    if h.shape != t.shape:
        raise ConfigError(f"height_above_ground has shape {h.shape}, expected {t.shape}")
    below = np.flatnonzero(~(h >= min_height))  # NaN counts as fallen
    if below.size == 0:
        return False, None
    return True, float(t[below[0]])


def percentile(values, q: float):
    """``q``-th percentile of ``values``, or None when there are none."""
    values = np.asarray(values, dtype=float)
    return float(np.percentile(values, q)) if values.size else None


def timing_metrics(sim_time_s: float, wall_time_s: float) -> dict:
    """The shared timing keys: ``sim_time_s``, ``wall_time_s``, ``realtime_factor``."""
    rtf = sim_time_s / wall_time_s if wall_time_s > 0 else float("nan")
    return {"sim_time_s": float(sim_time_s), "wall_time_s": float(wall_time_s),
            "realtime_factor": rtf}


#: Keys of :func:`task_residual_metrics`, each the residual of
#: :data:`~loco_drake.wbc.controller.TASK_RESIDUALS` it summarises.
TASK_RESIDUAL_KEYS = ("com_torque_Nm", "com_force_N", "stance_foot_mps2", "swing_foot_mps2",
                      "torso_radps2", "posture_rms_radps2")


def task_residual_metrics(residuals, contact, keep=None) -> dict:
    """How far the QP's solutions missed each task over a log: median and 95th percentile
    of the ``qp_task_residuals`` (:data:`~loco_drake.wbc.controller.TASK_RESIDUALS`).

    The CoM torque and force [N m, N] count the samples with a foot on the ground (in
    flight no contact force can meet them); a foot's linear acceleration [m/s²] counts as
    ``stance_foot`` or ``swing_foot`` by its contact flag; the torso [rad/s²] and the
    posture's root mean square [rad/s²] count every sample.  Failed QPs (negative,
    :data:`~loco_drake.wbc.controller.NO_RESIDUAL`) are left out.

    Args:
        residuals: (T, 6) logged ``qp_task_residuals``.
        contact: (T, 2) left/right contact flags of the same samples (> 0.5: in contact).
        keep: (T,) bool, the samples to use (e.g. those before a fall); None: all.

    Returns:
        ``{key: {"median", "p95"}}`` for :data:`TASK_RESIDUAL_KEYS` (None values for a
        task without a sample).
    """
    r = np.asarray(residuals, dtype=float)
    if r.ndim != 2 or r.shape[1] != len(TASK_RESIDUAL_KEYS):
        raise ConfigError(f"residuals has shape {r.shape}, expected (T, "
                          f"{len(TASK_RESIDUAL_KEYS)})")
    c = np.asarray(contact, dtype=float)
    if c.shape != (r.shape[0], 2):
        raise ConfigError(f"contact has shape {c.shape}, expected ({r.shape[0]}, 2)")
    use = np.ones(r.shape[0], dtype=bool) if keep is None else np.asarray(keep, dtype=bool)
    on = c > 0.5
    supported = use & on.any(axis=1)
    feet = r[:, 2:4]
    values = {
        "com_torque_Nm": r[supported, 0],
        "com_force_N": r[supported, 1],
        "stance_foot_mps2": feet[use[:, None] & on],
        "swing_foot_mps2": feet[use[:, None] & ~on],
        "torso_radps2": r[use, 4],
        "posture_rms_radps2": r[use, 5],
    }
    out = {}
    for key in TASK_RESIDUAL_KEYS:
        v = values[key]
        v = v[np.isfinite(v) & (v >= 0.0)]
        out[key] = {"median": percentile(v, 50), "p95": percentile(v, 95)}
    return out


def controller_metrics(controller, root_context, solver: str) -> dict:
    """The CONTRACT's QP and controller-tick keys of a ``WholeBodyController`` run.

    Returns:
        ``{"qp": {solves, failures, solve_ms_median, solve_ms_p99, solver},
        "controller_tick_ms_median", "controller_tick_ms_p99", "controller_pipelined"}``
        (the last: the QP ran in a second process, one period behind).
    """
    kernel = controller.kernel
    solves, failures = controller.counts(root_context)
    solve_ms = np.asarray(kernel.solve_times) * 1e3
    tick_ms = np.asarray(kernel.tick_times) * 1e3
    return {
        "qp": {"solves": solves, "failures": failures,
               "solve_ms_median": percentile(solve_ms, 50),
               "solve_ms_p99": percentile(solve_ms, 99), "solver": solver},
        "controller_tick_ms_median": percentile(tick_ms, 50),
        "controller_tick_ms_p99": percentile(tick_ms, 99),
        "controller_pipelined": bool(getattr(controller, "pipelined", False)),
    }
