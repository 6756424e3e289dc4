"""BID running embedded in the whole-body QP (thesis ch. 6 in ch. 4, §6.8.2).

:class:`WholeBodyRunningPlanner` turns the point-mass BID controller
(:class:`~loco_drake.running.bid_controller.BidRunningController`, re-used unchanged) into the
task references of the :class:`~loco_drake.systems.whole_body_controller.WholeBodyController`:

* stance: the desired external CoM force of the frozen stance polynomial (6.44)–(6.45) is the
  CoM task, the stance foot is in contact (forces allowed);
* flight: no foot in contact, so ``p_max = 0`` on both feet and the CoM force rows act on
  nothing (the CoM task is off; the desired force output is zero);
* both airborne feet swing to their BID aim points (6.42), the next-landing foot to the
  first, the other to the second, arriving at the predicted touch-down instants
  (:func:`~loco_drake.running.wb_swing.swing_step`);
* the torso stays upright with the reference heading; the angular momentum reference is
  zero (4.10), so the arms are free to swing against the legs.

At a touch-down the stance foot of the new plan is the *measured* sole position (the aim
point is frozen shortly before landing, see :mod:`loco_drake.running.wb_swing`).

While the gait is held (``HOLD``: another controller drives the robot) the planner keeps
its memory at the measured state (CoM, soles and their velocities), so that a launch — the
gait's first stance, begun from a walking single support — plans from the actual robot and
the airborne foot's swing reference starts where the foot is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from loco_drake.errors import ConfigError
from loco_drake.running.bid_controller import BidRunningController
from loco_drake.running.bid_params import BidPlannerParams
from loco_drake.running.gait_phase import HOLD, STANCE, GaitState
from loco_drake.running.run_memory import RunMemory, stance_leg_force
from loco_drake.running.wb_swing import FootSwingState, RunningSwingParams, swing_step
from loco_drake.tools.com_kinematics import CenterOfMassKinematics
from loco_drake.tools.validation import as_finite_array

#: Layout of the ``diagnostics`` output.
DIAGNOSTICS = (
    "time_to_touchdown",  # [s] until the next touch-down of the plan
    "touchdown_height",  # absolute z_TD of the next touch-down [m]
    "failures",  # planning failures so far
    "stance_index",  # current (stance) or upcoming (flight) stance
    "leg_length_iterations",  # (6.53) re-plannings of the last plan
    "safeguard_ticks",  # plans (ticks that replan) with an active touch-down safeguard (6.8)
    "reference_offset_x",  # re-anchoring of the joystick reference [m] (reference_leash)
    "reference_offset_y",
)

#: The output ports, in order.
OUTPUTS = ("com_force_desired", "contact_state", "foot_references", "torso_reference",
           "gait_timing", "landing_sole_height", "aim_points", "targets", "phase",
           "diagnostics")


@dataclass
class WholeBodyRunMemory:
    """Planner state between ticks (never changed in place).

    Attributes:
        bid: the BID controller memory.
        feet: left and right sole references.
    """

    bid: RunMemory
    feet: tuple
    perturbation: np.ndarray = None  # F̂ [N] sampled at the last update (None: zero)
    landing_sole_height: float = 0.0  # [m] sole of the upcoming stance above its floor

    def __deepcopy__(self, memo):
        return self


def _plan_key(bid: RunMemory) -> tuple:
    """What the outputs other than the feet, the landing sole and the contact flags are
    made of: the objects (by identity; the memories compared are both alive) and counters.
    Equal keys: equal outputs."""
    return (id(bid.plan), id(bid.targets), id(bid.aim), id(bid.gait_timing),
            id(bid.reference_offset), bid.failures, bid.index, bid.safeguard_ticks, bid.phase)


_ZERO3 = (0.0, 0.0, 0.0)


def _yaw_quaternion(yaw: float) -> list:
    return [math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw)]


class WholeBodyRunningPlanner(LeafSystem):
    """BID planner, running gait bookkeeping and swing references for the whole body.

    .. pydrake_system::

        name: WholeBodyRunningPlanner
        input_ports:
        - com_state
        - gait_state
        - plant_state
        - perturbation_estimate (optional)
        output_ports:
        - com_force_desired
        - contact_state
        - foot_references
        - torso_reference
        - gait_timing
        - landing_sole_height
        - aim_points
        - targets
        - phase
        - diagnostics

    ``com_state`` ``[x; ẋ]`` (6); ``gait_state`` (3) of the
    :class:`~loco_drake.systems.running_gait.RunningGaitStateMachine`; ``plant_state`` the
    robot's ``[q; v]`` (for the measured sole positions at touch-down);
    ``perturbation_estimate`` (3) [N] an observer's estimate ``F̂`` of the unknown force on
    the CoM (unconnected: zero), which the stance force leaves to the perturbation: the leg
    pushes ``m (ẍ_plan - g_vec) - F̂``, so that the CoM follows the frozen stance profile
    under a constant push (the running counterpart of the leaning force of (5.86)); with
    ``params.preview_perturbation`` the BID preview also plans with ``F̂`` as a known constant
    force (flights, focusing of the leg force and foot targeting in the perturbed dynamics,
    :func:`~loco_drake.running.plan_bid`), so that the frozen profile already contains the
    push and the leg force stays focused on the foot. A periodic
    unrestricted update every ``params.period`` [s] runs the BID controller and advances
    the swing references by one period; outputs are read from that state (and the time, for
    the force and the torso), so none has direct feedthrough: the update also writes every
    output that depends on the state alone into a discrete state of its own, which its
    port reads without a Python call. The sole positions come from compiled kinematics
    (:meth:`~loco_drake.tools.com_kinematics.CenterOfMassKinematics.frame_points`; a
    scratch plant Context where its joints are not supported, which supports one Context at
    a time).

    Outputs: ``com_force_desired`` (3) [N] external CoM force; ``contact_state`` (2);
    ``foot_references`` (2 × 19) sole references ``[p, ζ, v, ω, a, ω̇]``;
    ``torso_reference`` (7) ``[ζ; ω]``; ``gait_timing`` (2) ``[z_TD, T_s]``;
    ``landing_sole_height`` (1) [m] the measured sole of the current or upcoming stance above
    its floor (for a touch-down that waits for the foot);
    ``aim_points`` (6) [m]; ``targets`` (3 N) [m]; ``phase`` (1) 0 flight, 1 stance;
    ``diagnostics`` see :data:`DIAGNOSTICS`.

    Args:
        params: BID controller parameters (``mass`` the robot's total mass).
        targets: target source (see :mod:`loco_drake.running.joystick_targets`).
        plant, robot_instance, robot: the simulated plant, the robot's instance and config.
        initial_com_state: CoM ``[x; ẋ]`` at t = 0.
        initial_soles: sole positions at t = 0 [m], (2, 3) (the sole frames' origins).
        swing: swing shaping.
        heading: function of time → reference yaw [rad] for the feet and the torso.
        project_to_leg: command the point-foot projection (6.46) of the force.
        stance_point: ``p_SP`` (2, 3) [m], left and right, in the sole frame S of the
            point P on each foot that is the BID model's point foot (a (3,) serves both):
            the measured foothold at a touch-down, the point the leg force is focused
            through (so the centre of pressure the plan asks for), and the point the
            swing aims at the next target.  The sole references sent to the QP are the
            sole frame's, ``p_S = p_P - R_z(ψ) p_SP`` with the foot's reference yaw ψ
            (level feet).  Zero: the sole frame's origin.
    """

    def __init__(self, params: BidPlannerParams, targets, plant, robot_instance, robot,
                 initial_com_state, initial_soles, swing: RunningSwingParams | None = None,
                 heading=None, project_to_leg: bool = False, stance_point=(0.0, 0.0, 0.0)
                 ) -> None:
        super().__init__()
        point = np.asarray(stance_point, dtype=float)
        self._stance_point = as_finite_array(
            "stance_point", np.tile(point, (2, 1)) if point.shape == (3,) else point, (2, 3))
        self._moved_point = bool(np.any(self._stance_point != 0.0))
        self._params = params
        self._swing = swing if swing is not None else RunningSwingParams()
        self._heading = heading if heading is not None else (lambda t: 0.0)
        self._project = bool(project_to_leg)
        self._yaw_cache = None  # ((plan, plan time, stance index), (ψ_left, ψ_right))
        self.controller = BidRunningController(params, targets, point_feet=False)
        self.targets = targets
        self._plant = plant
        self._instance = robot_instance
        self._soles = [plant.GetFrameByName(f, robot_instance) for f in robot.sole_frames]
        try:
            self._sole_points = CenterOfMassKinematics(plant, robot_instance).frame_points(
                plant, self._soles, self._stance_point)
            self._scratch = None
        except ConfigError:  # a joint the compiled kinematics do not cover: Drake's calls
            self._sole_points = None
            self._scratch = plant.CreateDefaultContext()
        n_state = plant.num_positions(robot_instance) + plant.num_velocities(robot_instance)
        self._com_port = self.DeclareVectorInputPort("com_state", 6)
        self._gait_port = self.DeclareVectorInputPort("gait_state", 3)
        self._plant_port = self.DeclareVectorInputPort("plant_state", n_state)
        self._fhat_port = self.DeclareVectorInputPort("perturbation_estimate", 3)
        yaw0 = float(self._heading(0.0))
        soles = np.asarray(initial_soles, dtype=float) + np.array(
            [self._level_offset(yaw0, k) for k in range(2)])
        bid = self.controller.initial_memory(initial_com_state, soles)
        memory = WholeBodyRunMemory(bid, tuple(FootSwingState.at_rest(s) for s in soles))
        self._index = self.DeclareAbstractState(AbstractValue.Make(memory))
        self.DeclarePeriodicUnrestrictedUpdateEvent(params.period, 0.0, self._Update)
        timed = {self.abstract_state_ticket(self._index), self.time_ticket()}
        calcs = {"com_force_desired": (3, self._CalcForce),
                 "torso_reference": (7, self._CalcTorso)}
        # the outputs of the state alone: one discrete state each, written by the update
        values = self._state_outputs(memory)
        self._output_states = {}
        for name in OUTPUTS:
            if name in calcs:
                size, calc = calcs[name]
                self.DeclareVectorOutputPort(name, BasicVector(size), calc,
                                             prerequisites_of_calc=timed)
            else:
                self._output_states[name] = self.DeclareDiscreteState(values[name])
                self.DeclareStateOutputPort(name, self._output_states[name])

    @property
    def params(self) -> BidPlannerParams:
        """The BID controller parameters."""
        return self._params

    def memory(self, context) -> WholeBodyRunMemory:
        """The planner memory stored in this system's ``context``."""
        return context.get_abstract_state(self._index).get_value()

    def stance_records(self, context) -> list:
        """One :class:`~loco_drake.running.run_memory.StanceRecord` per touch-down."""
        return list(self.memory(context).bid.records)

    # ----------------------------------------------------------------- update
    def _level_offset(self, yaw: float, k: int) -> np.ndarray:
        """``R_z(yaw) p_SP`` [m] (3,): foot ``k``'s stance point from its sole origin, the
        foot level with yaw ``yaw`` [rad]."""
        x, y, z = self._stance_point[k].tolist()
        c, s = math.cos(yaw), math.sin(yaw)
        return np.array([c * x - s * y, s * x + c * y, z])

    def _measured_soles(self, context, velocities: bool = False):
        """Measured stance points of the feet (the sole frames' origins unless
        ``stance_point`` moves them) [m] (2, 3) (and velocities [m/s] (2, 3))."""
        x = self._plant_port.Eval(context)
        if self._sole_points is not None:
            p, v = self._sole_points(x)
            return (p, v) if velocities else p
        plant, ctx = self._plant, self._scratch
        plant.SetPositionsAndVelocities(ctx, self._instance, x)
        poses = [f.CalcPoseInWorld(ctx) for f in self._soles]
        p = np.array([X.multiply(q) for X, q in zip(poses, self._stance_point)])
        if not velocities:
            return p
        v = np.array([f.CalcSpatialVelocityInWorld(ctx).Shift(
            X.rotation().multiply(q)).translational()
            for f, X, q in zip(self._soles, poses, self._stance_point)])
        return p, v

    def _store(self, state, memory: WholeBodyRunMemory,
               previous: WholeBodyRunMemory | None = None) -> None:
        """Write ``memory`` and the outputs it determines into ``state``; with the
        ``previous`` memory (whose outputs ``state`` holds), only the outputs that can have
        changed: the feet and the landing sole every tick, the contact flags when they
        change, the rest when the plan, the targets or a counter do."""
        state.get_mutable_abstract_state(self._index).set_value(memory)
        write = state.get_mutable_discrete_state
        indices = self._output_states
        if previous is not None and _plan_key(previous.bid) == _plan_key(memory.bid):
            write(indices["foot_references"]).SetFromVector(self._foot_references(memory))
            write(indices["landing_sole_height"]).SetFromVector([memory.landing_sole_height])
            before, now = previous.bid.contact, memory.bid.contact
            if before is not now and (before != now).any():
                write(indices["contact_state"]).SetFromVector(memory.bid.contact)
            return
        for name, value in self._state_outputs(memory).items():
            write(indices[name]).SetFromVector(value)

    def _held(self, context, memory: WholeBodyRunMemory) -> WholeBodyRunMemory:
        """Memory of a held gait: the measured state, records and counters kept."""
        t = context.get_time()
        soles, velocities = self._measured_soles(context, velocities=True)
        old = memory.bid
        bid = self.controller.initial_memory(self._com_port.Eval(context), soles).replace(
            records=old.records, failures=old.failures, safeguard_ticks=old.safeguard_ticks,
            reference_offset=old.reference_offset, index=old.index)
        feet = tuple(FootSwingState(p.copy(), v.copy(), np.zeros(3), t, p.copy())
                     for p, v in zip(soles, velocities))
        return WholeBodyRunMemory(bid, feet)

    def _Update(self, context, state) -> None:
        t = context.get_time()
        memory = self.memory(context)
        gait = GaitState.from_vector(self._gait_port.Eval(context))
        if gait.phase == HOLD:
            self._store(state, self._held(context, memory))
            return
        com = self._com_port.Eval(context)
        bid = memory.bid
        j, stance = gait.stance_index, gait.phase == STANCE
        k = 0 if self.targets.side(j) > 0 else 1  # foot of stance j
        foothold = None
        soles = self._measured_soles(context)
        if stance and (bid.phase != STANCE or bid.index != j):
            foothold = soles[k]  # the executed foothold is measured
        f_hat = (np.array(self._fhat_port.Eval(context), dtype=float)
                 if self._fhat_port.HasValue(context) else None)
        new = self.controller.step(bid, t, com, gait, foothold, f_hat)
        feet = list(memory.feet)
        if (not stance) and memory.bid.phase == STANCE:  # take-off of foot k' of the stance
            k_up = 0 if self.targets.side(memory.bid.index) > 0 else 1
            f = feet[k_up]
            feet[k_up] = FootSwingState(f.position, f.velocity, f.acceleration, t, f.goal)
        plan = new.plan
        if plan is not None:
            dt = self._params.period
            t_first = new.plan_time + float(plan.touchdown_times[0])
            t_next = new.plan_time + float(plan.touchdown_times[1])
            floors = plan.footholds[:, 2]
            o = 1 - k
            if stance:
                foot = new.stance_foot
                feet[k] = FootSwingState(np.array(foot, dtype=float), np.zeros(3), np.zeros(3),
                                         feet[k].lift_time, np.array(foot, dtype=float))
            else:
                feet[k] = swing_step(feet[k], t, dt, new.aim[0], t_first, floors[0],
                                     self._swing)
            feet[o] = swing_step(feet[o], t, dt, new.aim[1], t_next, floors[1], self._swing)
        k_next = 0 if self.targets.side(gait.touchdowns) > 0 else 1  # foot of the next stance
        floor = 0.0 if new.targets is None else float(new.targets[1 if stance else 0, 2])
        self._store(state, WholeBodyRunMemory(new, tuple(feet), f_hat,
                                              float(soles[k_next, 2]) - floor), memory)

    # ----------------------------------------------------------------- outputs
    def _CalcForce(self, context, output) -> None:
        memory = self.memory(context)
        bid = memory.bid
        if not bid.contact.any():  # a foot is in contact only in a planned stance
            output.SetFromVector(_ZERO3)
            return
        force = stance_leg_force(bid, context.get_time(), self._params.mass, self._project,
                                 memory.perturbation)
        output.SetFromVector(force)

    def _foot_yaw(self, memory: WholeBodyRunMemory, k: int) -> float:
        plan = memory.bid.plan
        if plan is None:
            return float(self._heading(0.0))
        j = memory.bid.index
        first = 0 if self.targets.side(j) > 0 else 1
        stance_offset = 0 if k == first else 1
        t = memory.bid.plan_time + float(plan.touchdown_times[stance_offset])
        return float(self._heading(max(t, 0.0)))

    def _foot_yaws(self, memory: WholeBodyRunMemory) -> tuple:
        """``(ψ_left, ψ_right)`` [rad] of :meth:`_foot_yaw`, which depend on the plan, its
        time and the stance index only: kept for the plan they were computed for (the
        plan itself is held, so its identity is not reused)."""
        bid = memory.bid
        key = (bid.plan, bid.plan_time, bid.index)
        cached = self._yaw_cache
        if cached is not None and cached[0][0] is key[0] and cached[0][1:] == key[1:]:
            return cached[1]
        yaws = (self._foot_yaw(memory, 0), self._foot_yaw(memory, 1))
        self._yaw_cache = (key, yaws)
        return yaws

    def _foot_references(self, memory: WholeBodyRunMemory) -> np.ndarray:
        rows = []
        for k, (f, yaw) in enumerate(zip(memory.feet, self._foot_yaws(memory))):
            position = f.position.tolist()
            if self._moved_point:  # stance point -> sole origin
                dx, dy, dz = self._level_offset(yaw, k).tolist()
                position = [position[0] - dx, position[1] - dy, position[2] - dz]
            rows += position
            rows += _yaw_quaternion(yaw)
            rows += f.velocity.tolist()
            rows += _ZERO3
            rows += f.acceleration.tolist()
            rows += _ZERO3
        return np.array(rows)

    def _diagnostics(self, bid) -> list:
        plan = bid.plan
        offset = [float(bid.reference_offset[0]), float(bid.reference_offset[1])]
        if plan is None:
            return [0.0] * (len(DIAGNOSTICS) - 2) + offset
        return [max(plan.time_to_touchdown, 0.0), bid.gait_timing[0], bid.failures, bid.index,
                plan.leg_length_iterations, bid.safeguard_ticks] + offset

    def _state_outputs(self, memory: WholeBodyRunMemory) -> dict:
        """The values of the outputs that depend on the memory alone, by port name."""
        bid = memory.bid
        n = self._params.num_stances
        return {
            "contact_state": bid.contact,
            "foot_references": self._foot_references(memory),
            "gait_timing": bid.gait_timing,
            "landing_sole_height": [memory.landing_sole_height],
            "aim_points": bid.aim.reshape(6),
            "targets": np.zeros(3 * n) if bid.targets is None else bid.targets.reshape(3 * n),
            "phase": [max(bid.phase, 0)],
            "diagnostics": self._diagnostics(bid),
        }

    def _CalcTorso(self, context, output) -> None:
        yaw = float(self._heading(context.get_time()))
        output.SetFromVector(_yaw_quaternion(yaw) + [0.0, 0.0, 0.0])


def AddWholeBodyRunningPlanner(builder, *args, **kwargs) -> WholeBodyRunningPlanner:
    """Add a :class:`WholeBodyRunningPlanner` named ``running_planner`` to ``builder``."""
    system = builder.AddSystem(WholeBodyRunningPlanner(*args, **kwargs))
    system.set_name("running_planner")
    return system

