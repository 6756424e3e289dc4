"""The point-mass running experiment's log and metrics (CONTRACT keys plus the §6.8.1
figures).

* footholds: distance of every executed foothold after the first from the target it had at
  touch-down (``foothold_error_max_m``), apexes: highest CoM point of each flight after a
  planned stance against its target ``z_floor,next + Δz_apex`` (``apex_error_max_m``);
* Fig. 6.10: the CoM error to the joystick reference sampled at touch-down, compared with the
  unperturbed limit cycle (same foot, before the force) 4 s after the force ends
  (``residual_error_4s_after_force``);
* Fig. 6.11: foothold error one step after the force ends;
* Fig. 6.12: deviation of the force-line/floor intersection from the stance foot
  (:func:`intersection_deviation`);
* Fig. 6.7: the cross-over margin of every swing (:func:`crossover_margins`).

The figures of the ``max-down-force`` bisection come from
:meth:`~loco_drake.experiments.pointmass_run.experiment.PointMassRunExperiment.prepare`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from loco_drake.experiments.logs import read_logs

FIRST_STEPS = 3  # stances counted as "first steps" (Fig. 6.12)
STATIONARY_STEPS = 3  # last stances counted as "stationary"


@dataclass
class PointMassRunLog:
    """Logged signals of a run, sampled at the same times ``t`` (T,), with the planner's
    memory at the end and the time [s] of the fall (None: no fall)."""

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
    memory: object = None  # RunMemory of the BID planner
    fall_time: float | None = None

    @property
    def records(self) -> list:
        """One :class:`~loco_drake.running.run_memory.StanceRecord` per touch-down."""
        return list(self.memory.records)

    def arrays(self) -> dict:
        """The signals as a dict of arrays (for ``save_signal_log``), with the executed and
        target footholds and the touch-down times of the stance records."""
        signals = {k: v for k, v in self.__dict__.items() if k not in ("memory", "fall_time")}
        records = self.records
        return {**signals, "footholds_executed": footholds(records, "foothold"),
                "footholds_target": footholds(records, "target"),
                "touchdown_times": np.array([r.time for r in records])}


def footholds(records, kind: str) -> np.ndarray:
    """The executed (``kind="foothold"``) or target (``"target"``) foothold of every stance
    record [m], (K, 3)."""
    return np.array([getattr(r, kind) for r in records]).reshape(-1, 3)


def collect_log(built, root_context) -> PointMassRunLog:
    """The logged signals of ``built`` at ``root_context``, the planner memory and the fall
    time the simulator's monitor recorded."""
    t, data = read_logs(built.logs, root_context)
    state = data("state")
    return PointMassRunLog(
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
        memory=built.planner.memory(built.planner.GetMyContextFromRoot(root_context)),
        fall_time=built.fall_times[0] if built.fall_times else None,
    )


def _norms(values) -> np.ndarray:
    return np.linalg.norm(np.asarray(values, dtype=float).reshape(-1, 3), axis=1)


def compute_metrics(scenario, built, log: PointMassRunLog) -> dict:
    """The CONTRACT metrics that apply to point-mass running, plus scenario figures."""
    s, records, memory = scenario, log.records, log.memory
    forces = s.force_intervals()
    errors = _norms([r.foothold - r.target for r in records[1:]])
    apex = np.array([r.apex - r.apex_target for r in records if np.isfinite(r.apex)])
    metrics = {
        "terminal": s.terminal,
        "fell": log.fall_time is not None,
        "fall_time_s": log.fall_time,
        "steps_completed": len(records),
        "foothold_error_max_m": float(errors.max()) if errors.size else 0.0,
        "foothold_error_mean_m": float(errors.mean()) if errors.size else 0.0,
        "foothold_error_final_m": float(errors[-4:].max()) if errors.size else 0.0,
        "apex_error_max_m": float(np.abs(apex).max()) if apex.size else 0.0,
        "safeguard_count": int(sum(r.safeguard for r in records)),
        "safeguard_ticks": int(memory.safeguard_ticks),
        "planner_failures": int(memory.failures),
    }
    if forces:
        metrics.update(_force_metrics(s, forces, records))
    if s.course == "joystick" and not forces and records:
        metrics.update(_joystick_tracking(s, records))
    if not s.project_to_leg:
        metrics.update(_deviation_metrics(s, log))
    if s.crossover_clearance is not None:
        margins = crossover_margins(records)
        metrics["crossover_margin_min_m"] = float(margins.min()) if margins.size else None
        metrics["crossover_violations"] = int(np.count_nonzero(margins <= 0.0))
    if s.course == "stones":
        metrics["footholds_on_stones"] = bool(_on_stones(built.terrain, records))
    return metrics


def _force_metrics(s, forces, records) -> dict:
    """Foothold and apex errors before, one step after the ``forces`` and (joystick) the
    return to the limit cycle (:func:`_residual`)."""
    first = min(f.start for f in forces)
    last = max(f.end for f in forces)
    before = [r for r in records[1:] if r.time < first]
    out = {"force_start_s": first, "force_end_s": last}
    if before:
        out["foothold_error_unperturbed_max_m"] = float(
            _norms([r.foothold - r.target for r in before]).max()
        )
        apex_before = [abs(r.apex - r.apex_target) for r in before if np.isfinite(r.apex)]
        out["apex_error_unperturbed_max_m"] = float(max(apex_before)) if apex_before else 0.0
    after = [r for r in records if r.time >= last]
    if len(after) >= 2:  # the first touch-down after the force, then one step later
        out["foothold_error_one_step_after_force_m"] = float(
            np.linalg.norm(after[1].foothold - after[1].target)
        )
    if s.course == "joystick" and last < 1e8:
        out.update(_residual(s, records, first, last))
    return out


def touchdown_errors(scenario, records) -> tuple[np.ndarray, np.ndarray]:
    """CoM error to the joystick reference at each touch-down, ``(times (K,), e (K, 6))``:
    ``e = [x - x_js, y - y_js, ẋ - ẋ_js, ẏ - ẏ_js, z, ż]`` [m, m/s]."""
    times = np.array([r.time for r in records])
    state = np.array([r.com_state for r in records]).reshape(-1, 6)
    pos, vel, _ = scenario.make_reference().pose(times)
    e = np.column_stack([state[:, :2] - pos, state[:, 3:5] - vel, state[:, 2], state[:, 5]])
    return times, e


def _residual(scenario, records, first: float, last: float) -> dict:
    """Touch-down error 4 s after the force against the unperturbed limit cycle (same foot)."""
    times, e = touchdown_errors(scenario, records)
    parity = np.arange(times.size) % 2
    window_end = last + 4.0
    window = (times > window_end - scenario.controller_params().stride_time) & (
        times <= window_end
    )
    out = {}
    residual_pos, residual_vel = [], []
    for k in np.flatnonzero(window):
        nominal = np.flatnonzero((times < first) & (parity == parity[k]))[-2:]
        if nominal.size == 0:
            continue
        ref = e[nominal].mean(axis=0)
        residual_pos.append(float(np.linalg.norm(e[k, [0, 1, 4]] - ref[[0, 1, 4]])))
        residual_vel.append(float(np.linalg.norm(e[k, [2, 3, 5]] - ref[[2, 3, 5]])))
    if residual_pos:
        out["residual_error_4s_after_force"] = max(residual_pos)
        out["residual_velocity_error_4s_after_force"] = max(residual_vel)
    during = (times > first + 2.0) & (times <= last)
    if np.any(during):
        ref = e[(times < first)][-2:].mean(axis=0)
        out["limit_cycle_shift_during_force_m"] = float(
            np.max(np.linalg.norm(e[during][:, [0, 1, 4]] - ref[[0, 1, 4]], axis=1))
        )
    return out


def _joystick_tracking(scenario, records) -> dict:
    _, e = touchdown_errors(scenario, records)
    late = e[len(e) // 2 :]
    return {"touchdown_reference_offset_m": np.round(late[:, :2].mean(axis=0), 4).tolist()}


def intersection_deviation(scenario, log) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Deviation of the commanded force line's floor intersection from the stance foot.

    For every logged stance sample the line through the *measured* CoM along the commanded
    (here unprojected) leg force ``F_ext,des`` meets the floor at
    ``x_int = x - F_xy (z - z_floor) / F_z`` (6.21); the deviation is ``x_int - x_foot`` with
    the stance foot at the mean intersection of the frozen profile (6.27). Samples with
    ``F_z < 5 %`` of the weight (the 0/0 ends of the stance) are left out.

    Returns:
        ``(times (M,), deviation (M, 2) [m], stance number (M,))``.
    """
    weight = scenario.mass * 9.81
    rows_t, rows_d, rows_k = [], [], []
    stance_no = np.cumsum(np.diff(np.concatenate([[0.0], log.phase])) > 0.5)
    for side in (0, 1):
        on = log.contact[:, side] > 0.5
        force = log.leg_force_desired[:, 3 * side : 3 * side + 3]
        foot = log.feet[:, 3 * side : 3 * side + 3]
        ok = on & (force[:, 2] > 0.05 * weight)
        height = log.com[ok, 2] - foot[ok, 2]
        x_int = log.com[ok, :2] - force[ok, :2] * (height / force[ok, 2])[:, None]
        rows_t.append(log.t[ok])
        rows_d.append(x_int - foot[ok, :2])
        rows_k.append(stance_no[ok])
    order = np.argsort(np.concatenate(rows_t))
    return (
        np.concatenate(rows_t)[order],
        np.concatenate(rows_d)[order],
        np.concatenate(rows_k)[order],
    )


def _deviation_metrics(scenario, log) -> dict:
    _, dev, k = intersection_deviation(scenario, log)
    if not k.size:
        return {}
    stances = np.unique(k)
    norm = np.linalg.norm(dev, axis=1)

    def spread(sel):
        return float(norm[np.isin(k, sel)].max()) if len(sel) else None

    return {
        "intersection_deviation_first_steps_m": spread(stances[:FIRST_STEPS]),
        "intersection_deviation_stationary_m": spread(stances[-STATIONARY_STEPS:]),
        "intersection_deviation_max_m": float(norm.max()),
    }


def crossover_margins(records) -> np.ndarray:
    """Signed margin [m] by which each stance foot lies on its own side of the swing line of
    the other foot (from its previous to its next foothold); > 0 means no cross-over."""
    out = []
    for a, b, c in zip(records, records[1:], records[2:]):
        d = c.foothold[:2] - a.foothold[:2]
        length = float(np.hypot(*d))
        if length < 1e-9:
            continue
        normal = np.array([-d[1], d[0]]) / length
        out.append(b.side * float(normal @ (b.foothold[:2] - a.foothold[:2])))
    return np.array(out)


def _on_stones(terrain, records) -> bool:
    feet = np.array([r.foothold for r in records]).reshape(-1, 3)
    if not feet.size:
        return True
    heights = terrain.height(feet[:, 0], feet[:, 1])
    return bool(np.all(np.abs(np.atleast_1d(heights) - feet[:, 2]) < 1e-9))
