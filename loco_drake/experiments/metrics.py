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
