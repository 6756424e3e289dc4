"""The whole-body running experiment's log and metrics.

Besides the CONTRACT keys the metrics hold ``speed_steady_mps`` (mean forward CoM speed over
the steady window, from the end of the speed ramp + 1 s to the end), ``flight_fraction``
(mean over the steady strides of the time with both soles off the ground per stride,
touch-down to touch-down), ``foothold_error_max_m`` (distance of each landed sole from the
BID aim point it was sent to), ``target_deviation_max_m`` (landed sole from the joystick
target), and ``arm_swing_amplitude_rad`` (half the peak-to-peak shoulder pitch in the steady
window), and the figures of the torque-limited stance (:func:`stance_limit_metrics`): how
often the leg joints sit at their torque limit in stance, how much of the desired vertical
stance force the QP delivers, and how high the landing sole still is when the stance begins.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from loco_drake.experiments.logs import read_logs
from loco_drake.experiments.metrics import (
    controller_metrics,
    fall_detected,
    task_residual_metrics,
)
from loco_drake.experiments.run.diagram import RunDiagram
from loco_drake.experiments.run.scenario import RunScenario
from loco_drake.experiments.whole_body import pelvis_and_sole_positions
from loco_drake.systems.running_controller import DIAGNOSTICS
from loco_drake.wbc.controller import FOOT_REFERENCE_SIZE

#: A sole higher than this above the floor is off the ground [m].
AIRBORNE_HEIGHT = 0.01


@dataclass
class RunLog:
    """Signals of a run sampled at the times ``t`` (T,)."""

    t: np.ndarray
    state: np.ndarray
    com: np.ndarray
    com_velocity: np.ndarray
    com_force_desired: np.ndarray
    contact_state: np.ndarray
    phase: np.ndarray
    foot_wrenches: np.ndarray
    foot_references: np.ndarray
    aim_points: np.ndarray
    actuation: np.ndarray
    qp_success: np.ndarray
    qp_task_residuals: np.ndarray
    perturbation: np.ndarray
    reference: np.ndarray  # (T, 5) re-anchored joystick [x, y, vx, vy, heading]
    joystick: np.ndarray  # (T, 5) time-anchored joystick reference (as ``reference``)
    pelvis: np.ndarray
    soles: np.ndarray  # (T, 2, 3)
    shoulder_pitch: np.ndarray  # (T, 2) left, right [rad]
    mode: np.ndarray  # (T,) gait mode: 0 walk in, 1 run, 2 walk out (1 without walking)
    records: list = field(default_factory=list)  # StanceRecord per running touch-down

    def arrays(self) -> dict:
        """The signals as a dict (for ``save_signal_log``; without ``records``)."""
        return {k: v for k, v in self.__dict__.items() if k != "records"}


def collect_log(built: RunDiagram, root_context) -> RunLog:
    """The logged signals of ``built`` at ``root_context``, the pelvis and sole positions
    computed from the logged states, and the planner's stance records."""
    t, rows = read_logs(built.logs, root_context)
    state = rows("state")
    pelvis, soles = pelvis_and_sole_positions(built, state)
    plant, instance = built.plant, built.robot_instance
    shoulder = []
    for side in ("left", "right"):
        name = built.robot_config.side_joint(side, "shoulder_pitch")
        if name is None:  # no such role: no arm swing to measure
            shoulder.append(np.full(len(state), np.nan))
            continue
        joint = plant.GetJointByName(name, instance)
        shoulder.append(state[:, joint.position_start() - _first_position(plant, instance)])
    com = rows("com_state")
    joystick = np.array([built.reference.pose_row(float(ti)) for ti in t])
    reference = joystick.copy()
    diagnostics = rows("diagnostics")
    offset_at = DIAGNOSTICS.index("reference_offset_x")
    reference[:, :2] += diagnostics[:, offset_at:offset_at + 2]  # re-anchored reference
    return RunLog(
        t=t, state=state, com=com[:, :3], com_velocity=com[:, 3:],
        com_force_desired=rows("com_force_desired"), contact_state=rows("contact_state"),
        phase=rows("phase")[:, 0], foot_wrenches=rows("foot_wrenches"),
        foot_references=rows("foot_references"), aim_points=rows("aim_points"),
        actuation=rows("actuation"), qp_success=rows("qp_diagnostics")[:, 0],
        qp_task_residuals=rows("qp_task_residuals"),
        perturbation=rows("perturbation"), reference=reference, joystick=joystick,
        pelvis=pelvis, soles=soles, shoulder_pitch=np.stack(shoulder, axis=1),
        mode=rows("mode")[:, 0] if "mode" in built.logs else np.ones(t.size),
        records=built.planner.stance_records(built.planner.GetMyContextFromRoot(root_context)))


def _first_position(plant, instance) -> int:
    """Index of the instance's first position in the full plant q."""
    return int(min(plant.get_joint(j).position_start()
                   for j in plant.GetJointIndices(instance)))


# ---------------------------------------------------------------------------- metrics
def steady_window(scenario: RunScenario) -> float:
    """Start of the steady window [s]: 1 s after the speed ramp ends."""
    return scenario.joystick.ramp_start + scenario.joystick.ramp_time + 1.0


def stride_flight_fractions(log: RunLog, t_from: float, t_to: float) -> np.ndarray:
    """Per stride (touch-down to touch-down of the measured soles, inside ``[t_from,
    t_to]``): the fraction of its time with both soles off the ground [-]."""
    down = np.min(log.soles[:, :, 2], axis=1) <= AIRBORNE_HEIGHT
    starts = np.flatnonzero(down[1:] & ~down[:-1]) + 1  # touch-down samples
    starts = starts[(log.t[starts] >= t_from) & (log.t[starts] <= t_to)]
    out = []
    for a, b in itertools.pairwise(starts):
        out.append(float(np.mean(~down[a:b])))
    return np.array(out)


def compute_metrics(scenario: RunScenario, built: RunDiagram, log: RunLog,
                    root_context) -> dict:
    """The CONTRACT metrics of a running run plus its own figures."""
    fell, fall_time = fall_detected(log.t, log.pelvis[:, 2], scenario.fall_height)
    t_end = fall_time if fell else float(log.t[-1])
    kernel = built.controller.kernel
    memory = built.planner.memory(built.planner.GetMyContextFromRoot(root_context))
    return {
        "torque_limits": scenario.torque_limits,
        "speed_target_mps": scenario.joystick.speed,
        "fell": fell,
        "fall_time_s": fall_time,
        "steps_completed": len(log.records),
        **stride_metrics(scenario, log, t_end),
        **com_error_metrics(scenario, log, t_end),
        "stance_limits": stance_limit_metrics(log, kernel.model.joint_names,
                                              kernel.model.torque_limits, t_end,
                                              leg_role_joints(built.robot_config),
                                              kernel.model.mass * kernel.model.gravity),
        "at_position_limit": position_limit_metrics(
            log, built.robot_config, kernel.model.joint_names, kernel.model.q_index,
            kernel.model.q_lower, kernel.model.q_upper, t_end),
        **transition_metrics(built, log, root_context),
        "gait": gait_metrics(scenario, built),
        "planner_failures": int(memory.bid.failures),
        "safeguard_ticks": int(memory.bid.safeguard_ticks),
        **controller_metrics(built.controller, root_context, scenario.wbc.solver),
        "qp_task_residuals": task_residual_metrics(log.qp_task_residuals, log.contact_state,
                                                   log.t <= t_end),
        "torque_ratio_max": float(np.max(np.abs(log.actuation) / kernel.model.torque_limits)),
    }


def stride_metrics(scenario: RunScenario, log: RunLog, t_end: float) -> dict:
    """Figures of the steady window (from :func:`steady_window`, at least the last 2 s
    before ``t_end``, to ``t_end`` [s]): speed, flight fraction per stride, foothold and
    target errors of the landed soles and the arm swing."""
    t_steady = min(steady_window(scenario), max(t_end - 2.0, 0.0))
    steady = (log.t >= t_steady) & (log.t <= t_end)
    records = log.records
    aim_errors = _aim_errors(log, records)
    target_dev = np.array([np.linalg.norm(r.foothold[:2] - r.target[:2]) for r in records[2:]])
    fractions = stride_flight_fractions(log, t_steady, t_end)
    arms = log.shoulder_pitch[steady]
    arm_amp = None if np.isnan(arms).any() else \
        (float(np.max(np.ptp(arms, axis=0)) / 2.0) if arms.size else 0.0)
    return {
        "steady_window_s": [float(t_steady), float(t_end)],
        "speed_steady_mps": _steady_speed(log, steady),
        "flight_fraction": float(np.mean(fractions)) if fractions.size else 0.0,
        "flight_fraction_min": float(np.min(fractions)) if fractions.size else 0.0,
        "strides_measured": int(fractions.size),
        "foothold_error_max_m": float(np.max(aim_errors)) if aim_errors.size else None,
        "target_deviation_max_m": float(np.max(target_dev)) if target_dev.size else None,
        "arm_swing_amplitude_rad": arm_amp,
    }


def gait_metrics(scenario: RunScenario, built: RunDiagram) -> dict:
    """The designed gait (6.49)-(6.53): stance and flight time [s], touch-down and apex
    height [m], flight fraction [-], longest touch-down leg and stride [m]."""
    return {"stance_time_s": built.gait.stance_time,
            "flight_time_s": built.gait.flight_time,
            "touchdown_height_m": built.gait.touchdown_height,
            "apex_height_m": built.gait.apex_height,
            "flight_fraction_design": scenario.active_gait.flight_fraction,
            "max_touchdown_leg_length_m": built.design.max_touchdown_leg_length,
            "max_stride_m": built.design.max_stride}


#: A joint at or above this share of its torque limit is saturated [-].
SATURATION_SHARE = 0.99
#: Leg joint roles (per side) whose saturation :func:`stance_limit_metrics` reports.
LEG_JOINTS = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")


def leg_role_joints(robot) -> dict[str, list[str]]:
    """Leg role (:data:`LEG_JOINTS`) → the robot's joints of that role, left and right
    (from its ``joint_roles``; a role it does not list is left out)."""
    joints = {}
    for role in LEG_JOINTS:
        names = [robot.side_joint(side, role) for side in ("left", "right")]
        if any(names):
            joints[role] = [n for n in names if n]
    return joints


#: A joint within this distance of a position limit is at the limit [rad] (the QP's ACA rows
#: hold joints a little inside their limits, so an exact equality would rarely count).
POSITION_LIMIT_MARGIN = 0.02


def position_limit_metrics(log: RunLog, robot, joint_names, q_index, q_lower, q_upper,
                           t_end: float) -> dict:
    """Per leg role (:data:`LEG_JOINTS`) the share of ticks up to ``t_end`` [s] with the
    joint within :data:`POSITION_LIMIT_MARGIN` of its lower or upper position limit, split
    by the phase of that joint's own foot: ``{"stance": share, "swing": share}`` (left and
    right pooled; None for a phase with no tick).

    Args:
        log: the run's log (``state`` rows ``[q; v]`` of the robot, ``contact_state``).
        robot: the robot config (its ``joint_roles`` name each side's joints).
        joint_names, q_index, q_lower, q_upper: the actuated joints, their position
            indices in ``q`` and their limits [rad] (as the controller model holds them).
    """
    keep = log.t <= t_end
    column = {name: i for i, name in enumerate(joint_names)}

    def share(rows):
        values = np.concatenate(rows)
        return float(np.mean(values)) if values.size else None

    out = {}
    for role in LEG_JOINTS:
        stance, swing = [], []
        for k, side in enumerate(("left", "right")):
            name = robot.side_joint(side, role)
            if name is None or name not in column:
                continue
            i = column[name]
            q = log.state[:, int(q_index[i])]
            near = ((q <= q_lower[i] + POSITION_LIMIT_MARGIN)
                    | (q >= q_upper[i] - POSITION_LIMIT_MARGIN))
            contact = log.contact_state[:, k] > 0.5
            stance.append(near[keep & contact])
            swing.append(near[keep & ~contact])
        if stance:
            out[role] = {"stance": share(stance), "swing": share(swing)}
    return out


#: Stance ticks whose planned vertical CoM force is at least this share of the weight enter
#: the per-tick delivered-over-planned ratios (the ratio is meaningless near a zero plan).
PLANNED_FORCE_SHARE = 0.25


def stance_limit_metrics(log: RunLog, joint_names, torque_limits, t_end: float,
                         leg_joints: dict[str, list[str]], weight: float | None = None) -> dict:
    """Figures of the stance under torque limits, up to ``t_end`` [s].

    ``saturated_in_stance``: per leg role of ``leg_joints`` (role → joint names, from
    :func:`leg_role_joints`; left and right pooled) the fraction of the
    stance ticks (a foot in contact by the planner's contact state) with the commanded
    torque at >= :data:`SATURATION_SHARE` of its limit; ``vertical_force_ratio``: the QP's
    vertical foot force summed over the stance ticks over the desired vertical CoM force
    summed the same way (1: the QP delivers the BID force); ``vertical_force_delivered``:
    the same ratio tick by tick over the stance ticks whose planned vertical force is at
    least :data:`PLANNED_FORCE_SHARE` of the ``weight`` [N] (``m g``), its median, 5th
    percentile and the number of ticks (None without ``weight`` or such ticks);
    ``touchdown_sole_height_mm``: median and maximum height of the landing sole at the first
    stance tick [mm]; ``touchdown_swing_lag_mm``: median and maximum horizontal distance
    [mm] between the landing sole and its swing reference at the last logged sample before
    each touch-down (how far the QP's swing tracking is behind when the stance begins),
    with the touch-down ``time`` [s] of the maximum.
    """
    keep = log.t <= t_end
    stance = (np.sum(log.contact_state > 0.5, axis=1) > 0) & keep
    limits = np.asarray(torque_limits, dtype=float)
    names = list(joint_names)
    saturated = np.abs(log.actuation) >= SATURATION_SHARE * limits
    share = {}
    for role, joints in leg_joints.items():
        cols = [names.index(n) for n in joints if n in names]
        if cols and np.any(stance):
            share[role] = float(np.mean(saturated[stance][:, cols]))
    wrenches = log.foot_wrenches.reshape(len(log.t), 2, 6)
    desired = float(np.sum(log.com_force_desired[stance, 2]))
    delivered = float(np.sum(wrenches[stance][:, :, 5]))
    per_tick = None
    if weight is not None:
        planned = log.com_force_desired[:, 2]
        loaded = stance & (planned >= PLANNED_FORCE_SHARE * weight)
        if np.any(loaded):
            ratio = np.sum(wrenches[loaded][:, :, 5], axis=1) / planned[loaded]
            per_tick = {"median": float(np.median(ratio)),
                        "p5": float(np.percentile(ratio, 5)), "ticks": int(ratio.size)}
    heights, lags, lag_times = [], [], []
    for k in range(2):
        contact = (log.contact_state[:, k] > 0.5) & keep
        starts = np.flatnonzero(contact[1:] & ~contact[:-1]) + 1
        heights.extend(log.soles[starts, k, 2])
        before = starts - 1  # the last swing sample
        row = FOOT_REFERENCE_SIZE * k  # the foot's [p, ζ, ...] row, p first
        reference = log.foot_references[before, row:row + 2]
        lags.extend(np.linalg.norm(log.soles[before, k, :2] - reference, axis=1))
        lag_times.extend(log.t[starts])
    heights = 1000.0 * np.asarray(heights)
    lags = 1000.0 * np.asarray(lags)
    return {
        "saturated_in_stance": share,
        "vertical_force_ratio": delivered / desired if desired > 0 else None,
        "vertical_force_delivered": per_tick,
        "touchdown_sole_height_mm": ({"median": float(np.median(heights)),
                                      "max": float(np.max(heights))} if heights.size else None),
        "touchdown_swing_lag_mm": ({"median": float(np.median(lags)),
                                    "max": float(np.max(lags)),
                                    "time": float(lag_times[int(np.argmax(lags))])}
                                   if lags.size else None),
    }


def com_error_metrics(scenario: RunScenario, log: RunLog, t_end: float) -> dict:
    """CoM error against the joystick (Fig. 6.15) from the first push to ``t_end``.

    ``com_error``: ``x_min``, ``x_max``, ``x_mean`` and ``y_abs_max`` [m] of
    ``x_CoM - x_ref`` against the re-anchored reference the targets follow (``reference``)
    and against the time-anchored joystick (``joystick``); the same against the reference
    over the second before the first push (``before_push``, the steady error of the gait)
    and from 1 s after the last push ends to ``t_end`` (``after_pushes``, the steady error
    once recovered; None when that window is shorter than 0.5 s or the run fell before it).
    Empty without pushes.
    """
    if not scenario.forces:
        return {}
    t0 = min(r[0] for r in scenario.forces)
    t_settled = max(r[1] for r in scenario.forces) + 1.0

    def stats(mask, ref):
        if not np.any(mask):
            return None
        e = log.com[mask, :2] - ref[mask, :2]
        return {"x_min": float(e[:, 0].min()), "x_max": float(e[:, 0].max()),
                "x_mean": float(e[:, 0].mean()), "y_abs_max": float(np.abs(e[:, 1]).max())}

    during = (log.t >= t0) & (log.t <= t_end)
    before = (log.t >= t0 - 1.0) & (log.t < t0)
    after = (log.t >= t_settled) & (log.t <= t_end) if t_end - t_settled >= 0.5 else None
    return {"com_error": {"reference": stats(during, log.reference),
                          "joystick": stats(during, log.joystick),
                          "before_push": stats(before, log.reference),
                          "after_pushes": None if after is None
                          else stats(after, log.reference)}}


def transition_metrics(built: RunDiagram, log: RunLog, root_context) -> dict:
    """Walk → run → walk: ``transition`` with the launch and hand-over times [s], the
    running stances between them, the peak forward CoM speed (mean over 0.5 s windows)
    [m/s], the time walked after the hand-over [s], the final mode and the final horizontal
    CoM speed [m/s]; empty for a run without walking."""
    if built.mode_switch is None:
        return {}
    t_h = float(built.handover.handover(built.handover.GetMyContextFromRoot(root_context))[0])
    records = built.planner.stance_records(built.planner.GetMyContextFromRoot(root_context))
    window = max(round(0.5 / max(log.t[1] - log.t[0], 1e-9)), 1)
    vx = np.convolve(log.com_velocity[:, 0], np.ones(window) / window, mode="valid")
    walked = float(log.t[-1] - t_h) if np.isfinite(t_h) and log.mode[-1] == 2 else 0.0
    return {"transition": {
        "launch_time_s": float(built.mode_switch.launch_time),
        "handover_time_s": t_h if np.isfinite(t_h) else None,
        "running_stances": len(records),
        "peak_speed_mps": float(vx.max()) if vx.size else 0.0,
        "walked_after_handover_s": walked,
        "final_mode": ("walk_in", "run", "walk_out")[round(log.mode[-1])],
        "final_speed_mps": float(np.linalg.norm(log.com_velocity[-1, :2])),
    }}


def _aim_errors(log: RunLog, records) -> np.ndarray:
    """Landed sole (record) to the aim point commanded 0.05 s before its touch-down [m]."""
    out = []
    for r in records[1:]:
        i = int(np.searchsorted(log.t, r.time - 0.05))
        if i <= 0:
            continue
        # in flight, aim_points[0] is the foot that lands next
        aim = log.aim_points[i, 0:3]
        out.append(float(np.linalg.norm(r.foothold[:2] - aim[:2])))
    return np.array(out)


def _steady_speed(log: RunLog, steady: np.ndarray) -> float:
    """Mean forward CoM speed [m/s] along the reference heading over the window."""
    if np.count_nonzero(steady) < 2:
        return 0.0
    v = log.com_velocity[steady, :2]
    heading = log.reference[steady, 4]
    forward = v[:, 0] * np.cos(heading) + v[:, 1] * np.sin(heading)
    return float(np.mean(forward))
