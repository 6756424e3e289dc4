"""Per-tick BID running control of the point-foot biped (thesis §6.3–6.6, §6.8.1).

:class:`BidRunningController` is the pure kernel behind
:class:`~loco_drake.systems.bid_planner.BidPlanner`: every control tick it takes the measured
CoM state and the gait phase (:class:`~loco_drake.running.gait_phase.GaitState`), asks a
target source for the previewed footholds, re-plans with
:func:`~loco_drake.running.bid_plan.plan_bid_inputs` (flight: first foothold free; stance: the
profile frozen at touch-down and the second foothold free, (6.42)–(6.43)) and returns a new
immutable :class:`~loco_drake.running.run_memory.RunMemory` holding the plan, the feet, and the
per-stance records. :class:`~loco_drake.running.bid_params.BidPlannerParams` are its
parameters.

The commanded stance force is the frozen profile (6.44)–(6.45) evaluated at the current time
(:func:`~loco_drake.running.run_memory.stance_leg_force`), optionally projected onto the leg
(6.46). Planning failures (:class:`~loco_drake.errors.LocoDrakeError`) never propagate: the
previous plan is kept and the failure counted. The touch-down safeguard (6.8) acts inside the
planner and is counted. With the ``"periodic"`` terminal the preview ends in the take-off
velocity of the periodic gait (:mod:`loco_drake.running.periodic_gait`).
"""

from __future__ import annotations

from math import sqrt

import numpy as np

from loco_drake.errors import ConfigError, LocoDrakeError
from loco_drake.running.bid_inputs import BidInputs
from loco_drake.running.bid_params import BidPlannerParams
from loco_drake.running.bid_plan import plan_bid_inputs
from loco_drake.running.feasibility import plan_bid_with_leg_length_limit
from loco_drake.running.flight import GRAVITY
from loco_drake.running.footholds import leash_reference_offset
from loco_drake.running.gait_phase import FLIGHT, STANCE, GaitState
from loco_drake.running.periodic_gait import (
    periodic_perturbation_response,
    periodic_takeoff_gains,
)
from loco_drake.running.run_memory import NO_CONTACT, STANCE_CONTACT, RunMemory, StanceRecord


def _swing(start, start_time, goal, goal_time, time, height) -> np.ndarray:
    """Swing-foot point between ``start`` and ``goal`` with a sine arc [m]."""
    span = goal_time - start_time
    s = 1.0 if span <= 1e-9 else min(max((time - start_time) / span, 0.0), 1.0)
    p = (1.0 - s) * start + s * goal
    p[2] += height * np.sin(np.pi * s)
    return p


class BidRunningController:
    """Pure per-tick BID running control (see module docstring).

    Args:
        params: controller parameters.
        targets: a target source (``footholds(first_index, touchdown_times, previous)`` and
            ``side(index)``, see :mod:`loco_drake.running.joystick_targets`).
        point_feet: publish the point feet's positions every tick (``RunMemory.feet``: a
            sine-arc swing to the aim points); False leaves them at the initial feet, for a
            caller with swing feet of its own.
    """

    def __init__(self, params: BidPlannerParams, targets, point_feet: bool = True) -> None:
        self.params = params
        self.targets = targets
        self._point_feet = bool(point_feet)
        self._gains = periodic_takeoff_gains(params) if params.terminal == "periodic" else None
        self._gain_e, self._lean_e = (periodic_perturbation_response(params)
                                      if params.preview_perturbation else (0.0, 0.0))
        if params.reference_leash is not None and not hasattr(targets, "reference"):
            raise ConfigError(
                "reference_leash needs a target source with a joystick reference, not "
                f"{type(targets).__name__}"
            )

    def _footholds(self, m: RunMemory, first_index: int, times, previous=None) -> np.ndarray:
        """Targets of the source, on the re-anchored reference if there is a leash."""
        if self.params.reference_leash is None:
            return self.targets.footholds(first_index, times, previous)
        return self.targets.footholds(first_index, times, previous, offset=m.reference_offset)

    def _reanchor(self, m: RunMemory, time: float, com, perturbation=None) -> RunMemory:
        """At a touch-down: the reference offset that keeps the CoM on the leash; with a
        previewed ``perturbation`` acceleration [m/s²] the CoM is expected leaning into it
        by ``d_e e``
        (:func:`~loco_drake.running.periodic_gait.periodic_perturbation_response`)."""
        p = self.params
        if p.reference_leash is None:
            return m
        x, y, vx, vy, heading = self.targets.reference.pose_row(float(time))
        lean = None if perturbation is None else self._lean_e * perturbation[:2]
        offset = leash_reference_offset(
            m.reference_offset, com[:2], [x, y], [vx, vy], heading, p.stance_time,
            p.reference_leash, lean,
        )
        return m.replace(reference_offset=offset)

    def initial_memory(self, com_state, feet) -> RunMemory:
        """Memory before the first tick: feet at ``feet`` (2, 3) [m], gait timing nominal."""
        com = np.asarray(com_state, dtype=float)
        first = self.targets.footholds(0, self._nominal_times(com, None, 0.0))[0]
        feet = np.array(feet, dtype=float)
        timing = np.array([first[2] + self.params.touchdown_height, self.params.stance_time])
        return RunMemory(
            feet=feet, lift=feet.copy(), gait_timing=timing, stance_foot=feet[0].copy()
        )

    def _nominal_times(self, com, floor, now) -> np.ndarray:
        p = self.params
        z_td = (0.0 if floor is None else floor) + p.touchdown_height
        z, zd = float(com[2]), float(com[5])
        rad = max(2.0 * max(z - z_td, 0.0) / GRAVITY + (zd / GRAVITY) ** 2, 0.0)
        first = now + max(zd / GRAVITY + sqrt(rad), 0.0)
        return first + p.stride_time * np.arange(p.num_stances)

    def _touchdown_times(self, memory: RunMemory, index: int, com, now) -> np.ndarray:
        """Absolute previewed touch-down times of stances ``index …`` from the last plan."""
        p = self.params
        if memory.plan is None:
            return self._nominal_times(com, None, now)
        times = memory.plan_time + memory.plan.touchdown_times[index - memory.plan_index :]
        extra = p.num_stances - times.size
        if extra > 0:
            times = np.append(times, times[-1] + p.stride_time * np.arange(1, extra + 1))
        return times

    def step(self, memory: RunMemory, time: float, com_state, gait: GaitState,
             foothold=None, perturbation=None) -> RunMemory:
        """One control tick at ``time`` [s] with CoM ``[x; ẋ]`` and the current gait phase;
        ``foothold`` [m] (≥ 2,): at a touch-down, the measured position of the landed foot
        (None: the aim point it was sent to, or its target before any plan);
        ``perturbation`` [N] (3,): an estimate of the unknown force on the CoM, planned with
        as a known constant force if ``params.preview_perturbation`` (None: zero)."""
        p = self.params
        com = np.asarray(com_state, dtype=float)
        j, stance = gait.stance_index, gait.phase == STANCE
        touchdown = stance and (memory.phase != STANCE or memory.index != j)
        takeoff = (not stance) and memory.phase == STANCE
        m = memory
        e_preview = (None if perturbation is None or not p.preview_perturbation
                     else np.asarray(perturbation, dtype=float) / p.mass)
        if touchdown:
            m = self._on_touchdown(m, j, time, com, gait, foothold)
            m = self._reanchor(m, time, com, e_preview)
        elif takeoff:
            m = self._on_takeoff(m, time, com)
        elif not stance:
            m = m.replace(flight_max_z=max(m.flight_max_z, float(com[2])))
        if not (touchdown or takeoff or self._replan_due(m, time, j, gait.phase)):
            return self._publish(m, time, j, stance)  # sample the last plan
        times = self._touchdown_times(m, j, com, time)
        previous = (
            m.records[-1].foothold
            if (m.records and not stance)
            else (m.stance_foot if stance else None)
        )
        # one target beyond the preview gives the step after it (terminal velocity)
        times = np.append(times, times[-1] + p.stride_time)
        ahead = self._footholds(m, j, times, previous)
        targets, beyond = ahead[:-1], ahead[-1, :2]
        feet_xy = targets[:, :2].copy()
        if stance:
            feet_xy[0] = m.stance_foot[:2]
        fresh = stance and m.frozen is None  # plan a stance from now
        if stance:
            t_phase = 0.0 if fresh else min(max(time - m.touchdown_time, 0.0), p.stance_time)
        else:
            t_phase = max(time - gait.start_time, 0.0)
        try:
            inputs = BidInputs(
                com_position=com[:3],
                com_velocity=com[3:],
                phase="stance" if stance else "flight",
                time_in_phase=t_phase,
                floor_heights=targets[:, 2],
                stance_times=p.stance_time,
                apex_heights=p.apex_height,
                touchdown_heights=p.touchdown_height,
                desired_footholds=feet_xy,
                terminal="stop" if p.terminal == "stop" else "velocity",
                terminal_velocity=self._terminal_velocity(feet_xy, beyond, e_preview),
                current_stance_coefficients=None if fresh else m.frozen,
                min_apex_above_touchdown=p.min_apex_above_touchdown,
                propagate_velocity_error=p.propagate_velocity_error,
                perturbation_acceleration=e_preview,
                stance_perturbation_share=p.preview_stance_share,
            )
            if p.max_touchdown_leg_length is not None:
                plan = plan_bid_with_leg_length_limit(inputs, p.max_touchdown_leg_length)
            else:
                plan = plan_bid_inputs(inputs)
        except LocoDrakeError:
            return self._publish(
                m.replace(failures=m.failures + 1, phase=gait.phase, index=j, targets=targets),
                time,
                j,
                stance,
            )
        changes = {
            "plan": plan,
            "plan_time": time,
            "plan_index": j,
            "targets": targets,
            "aim": plan.aim_points,
            "phase": gait.phase,
            "index": j,
        }
        if fresh:
            changes.update(frozen=plan.coefficients[0], touchdown_time=time)
        if stance:
            changes["gait_timing"] = np.array([plan.touchdown_states[1, 0, 2], p.stance_time])
        else:
            guarded = bool(plan.safeguard_active[0])
            changes.update(
                gait_timing=np.array([plan.touchdown_states[0, 0, 2], p.stance_time]),
                flight_safeguard=m.flight_safeguard or guarded,
                safeguard_ticks=m.safeguard_ticks + int(guarded),
                apex_target=float(targets[0, 2] + p.apex_height),
            )
        return self._publish(m.replace(**changes), time, j, stance)

    def _replan_due(self, m: RunMemory, time: float, j: int, phase) -> bool:
        """Whether this tick solves the preview again: always without a plan of the current
        phase and stance (or, in stance, without a frozen profile), else once
        ``params.replan_period`` has passed since the last plan."""
        if m.plan is None or m.phase != phase or m.index != j or m.plan_index != j:
            return True
        if phase == STANCE and m.frozen is None:
            return True
        return time - m.plan_time >= self.params.replan_period - 1e-9

    def _terminal_velocity(self, feet_xy: np.ndarray, beyond: np.ndarray,
                           perturbation=None) -> np.ndarray | None:
        """Periodic-gait take-off velocity after the last previewed stance [m/s], (2,).

        ``Δ_b`` is the step onto the last previewed foot, ``Δ_a`` the step from it to the
        target ``beyond`` the preview
        (:func:`~loco_drake.running.periodic_gait.periodic_takeoff_gains`); with the previewed
        ``perturbation`` acceleration [m/s²] (3,), the periodic gait of the perturbed dynamics
        (:func:`~loco_drake.running.periodic_gait.periodic_takeoff_perturbation_gain`).
        """
        if self._gains is None:
            return None
        c_a, c_b = self._gains
        v = c_a * (beyond - feet_xy[-1]) + c_b * (feet_xy[-1] - feet_xy[-2])
        if perturbation is not None:
            v = v + self._gain_e * perturbation[:2]
        return v

    def _on_touchdown(self, m: RunMemory, j: int, time: float, com, gait,
                      foothold=None) -> RunMemory:
        target = (
            m.targets[0]
            if m.targets is not None and m.index == j
            else self._footholds(m, j, [time] * self.params.num_stances)[0]
        )
        foot = m.aim[0].copy() if m.plan is not None and m.index == j else target.copy()
        if foothold is not None:
            foot[:2] = np.asarray(foothold, dtype=float)[:2]
        foot[2] = target[2]
        first = j == 0  # the drop before the first stance was not planned
        record = StanceRecord(
            j,
            self.targets.side(j),
            time,
            foot,
            target.copy(),
            m.flight_safeguard,
            float("nan") if first else m.flight_max_z,
            float("nan") if first else m.apex_target,
            com.copy(),
        )
        frozen, touchdown_time = None, gait.start_time
        if (self.params.stance_from_flight_plan and foothold is None and m.plan is not None
                and m.index == j and m.phase == FLIGHT and m.plan_index == j):
            # the flight plan's stance 0 is this stance, from its predicted touch-down
            frozen = m.plan.coefficients[0].copy()
            touchdown_time = m.plan_time + float(m.plan.touchdown_times[0])
        return m.replace(
            records=m.records + (record,),
            stance_foot=foot,
            touchdown_time=touchdown_time,
            frozen=frozen,
            flight_safeguard=False,
        )

    def _on_takeoff(self, m: RunMemory, time: float, com) -> RunMemory:
        k = 0 if self.targets.side(m.index) > 0 else 1
        lift = m.lift.copy()
        lift[k] = m.stance_foot
        lift_time = list(m.lift_time)
        lift_time[k] = time
        return m.replace(
            lift=lift, lift_time=tuple(lift_time), frozen=None, flight_max_z=float(com[2])
        )

    def _publish(self, m: RunMemory, time: float, j: int, stance: bool) -> RunMemory:
        """Feet and contact flags of this tick."""
        k = 0 if self.targets.side(j) > 0 else 1
        plan = m.plan
        if plan is None:  # no foot in contact, the feet where they are
            return m.replace(contact=NO_CONTACT)
        contact = STANCE_CONTACT[k] if stance and m.frozen is not None else NO_CONTACT
        if not self._point_feet:
            return m.replace(contact=contact)
        o = 1 - k
        feet = m.feet.copy()
        h = self.params.swing_height
        t_next = m.plan_time + plan.touchdown_times[1]
        if stance:
            feet[k] = m.stance_foot
            feet[o] = _swing(m.lift[o], m.lift_time[o], m.aim[1], t_next, time, h)
        else:
            t_land = m.plan_time + plan.touchdown_times[0]
            feet[k] = _swing(m.lift[k], m.lift_time[k], m.aim[0], t_land, time, h)
            feet[o] = _swing(m.lift[o], m.lift_time[o], m.aim[1], t_next, time, h)
        return m.replace(feet=feet, contact=contact)
