"""The footstep plan of the walk that takes over from BID running at a touch-down.

:class:`RunToWalkFootsteps` watches the running gait and, at the first touch-down after a
given time, freezes a :class:`~loco_drake.walking.footsteps.FootstepPlan` whose first single
support begins at that touch-down on the landed foot, with the airborne foot's next foothold
from the measured DCM (:func:`~loco_drake.running.transitions.walk_out_footholds`). Before the
hand-over it publishes the plan a hand-over *now* would give, starting now (its initial
double support): the walking planner of the walking-out chain then already holds the stance
foot of the hand-over when it begins (it freezes the executed footholds of its input plan).

:class:`WalkOutFootholds` passes the walking planner's (adjusted) footholds to the swing-foot
planner with the footholds of the plan's steps 0 and 1 (the swing start and the stance foot)
from the frozen plan: the planner froze its step-0 foothold before the hand-over.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from loco_drake.running.gait_phase import STANCE, GaitState
from loco_drake.running.transitions import walk_out_footholds
from loco_drake.tools.validation import check_nonnegative, check_positive
from loco_drake.walking.footsteps import FootstepPlan


class RunToWalkFootsteps(LeafSystem):
    """Footstep plan of the walk after a run (see the module docstring).

    .. pydrake_system::

        name: RunToWalkFootsteps
        input_ports:
        - running_gait_state
        - plant_state
        - com_state
        output_ports:
        - footstep_plan
        - handover_time

    ``running_gait_state`` (3) of the
    :class:`~loco_drake.systems.running_gait.RunningGaitStateMachine`; ``plant_state`` the
    robot's ``[q; v]``; ``com_state`` ``[x; ẋ]`` (6). A periodic unrestricted update every
    ``period`` [s] takes the hand-over at the first stance that began at or after
    ``earliest`` [s], ``delay`` [s] after its touch-down, and stores the frozen plan and the
    hand-over time. ``footstep_plan`` (abstract ``FootstepPlan``): the frozen plan, before
    the hand-over the plan of a hand-over now (direct feedthrough from the inputs);
    ``handover_time`` (1) [s] (NaN before it) from the state. Keeps a scratch plant
    Context: one Context at a time.

    Args:
        plant, robot_instance, robot: the simulated plant, the robot's instance and config.
        first_side: foot of running stance 0 (+1 left, -1 right).
        earliest: the hand-over is a touch-down at or after this time [s].
        step_time, double_support_time: timing of the walk [s].
        step_width: lateral distance of the feet [m].
        time_constant: DCM time constant b [s] of the walking planner.
        max_step: longest step of the walk [m].
        delay: the hand-over is this long after the touch-down [s].
        heading: heading of the walk [rad].
        period: update period [s].
    """

    def __init__(self, plant, robot_instance, robot, first_side: int, earliest: float,
                 step_time: float, double_support_time: float, step_width: float,
                 time_constant: float, max_step: float, delay: float = 0.0,
                 heading: float = 0.0, period: float = 1e-3) -> None:
        super().__init__()
        self._first_side = 1 if first_side > 0 else -1
        self.earliest = check_nonnegative("earliest", earliest)
        self._step_time = check_positive("step_time", step_time)
        self._ds = check_positive("double_support_time", double_support_time)
        self._width = check_positive("step_width", step_width)
        self._b = check_positive("time_constant", time_constant)
        self._max_step = check_positive("max_step", max_step)
        self._delay = check_nonnegative("delay", delay)
        self._heading = float(heading)
        self._plant, self._instance = plant, robot_instance
        self._scratch = plant.CreateDefaultContext()
        self._soles = [plant.GetFrameByName(f, robot_instance) for f in robot.sole_frames]
        n = plant.num_positions(robot_instance) + plant.num_velocities(robot_instance)
        self._gait_port = self.DeclareVectorInputPort("running_gait_state", 3)
        self._plant_port = self.DeclareVectorInputPort("plant_state", n)
        self._com_port = self.DeclareVectorInputPort("com_state", 6)
        self._model = FootstepPlan(np.array([[0.0, -0.1, 0.0], [0.0, 0.1, 0.0]]),
                                   ("right", "left"), step_time,
                                   double_support_time=double_support_time)
        self._index = self.DeclareAbstractState(AbstractValue.Make((math.nan, self._model)))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._Update)
        self.DeclareAbstractOutputPort("footstep_plan", lambda: AbstractValue.Make(self._model),
                                       self._CalcPlan)
        self.DeclareVectorOutputPort(
            "handover_time", BasicVector(1),
            lambda c, o: o.SetFromVector([self.handover(c)[0]]),
            prerequisites_of_calc={self.abstract_state_ticket(self._index)})

    def handover(self, context) -> tuple:
        """``(handover time [s] or NaN, frozen plan)`` stored in ``context``."""
        return context.get_abstract_state(self._index).get_value()

    def _plan_now(self, context, start_time: float) -> FootstepPlan:
        gait = GaitState.from_vector(self._gait_port.Eval(context))
        j = gait.touchdowns - 1 if gait.phase == STANCE else gait.touchdowns
        side = self._first_side if j % 2 == 0 else -self._first_side
        plant, ctx = self._plant, self._scratch
        plant.SetPositionsAndVelocities(ctx, self._instance, self._plant_port.Eval(context))
        soles = [f.CalcPoseInWorld(ctx).translation() for f in self._soles]
        k = 0 if side > 0 else 1
        stance = soles[k].copy()
        stance[2] = 0.0  # flat ground
        swing = soles[1 - k].copy()
        swing[2] = max(swing[2], 0.0)
        com = self._com_port.Eval(context)
        dcm = com[:2] + self._b * com[3:5]
        footholds, sides = walk_out_footholds(
            side, stance, swing, dcm, self._heading, self._width, self._b,
            self._step_time - self._ds, self._max_step)
        return FootstepPlan(footholds, sides, self._step_time,
                            yaws=np.full(4, self._heading), double_support_time=self._ds,
                            start_time=start_time)

    def _CalcPlan(self, context, output) -> None:
        t_h, plan = self.handover(context)
        if math.isnan(t_h):
            plan = self._plan_now(context, context.get_time())
        output.set_value(plan)

    def _Update(self, context, state) -> EventStatus:
        if not math.isnan(self.handover(context)[0]):
            return EventStatus.DidNothing()
        gait = GaitState.from_vector(self._gait_port.Eval(context))
        t = context.get_time()
        if not (gait.phase == STANCE and gait.start_time >= self.earliest - 1e-9
                and t >= gait.start_time + self._delay - 1e-9):
            return EventStatus.DidNothing()
        # single support of step 1 begins now: start_time + T + T_ds = t
        plan = self._plan_now(context, t - self._step_time - self._ds)
        state.get_mutable_abstract_state(self._index).set_value((t, plan))
        return EventStatus.Succeeded()


class WalkOutFootholds(LeafSystem):
    """The walking planner's footholds with those of steps 0 and 1 from the footstep plan.

    .. pydrake_system::

        name: WalkOutFootholds
        input_ports:
        - footholds
        - footstep_plan
        output_ports:
        - footholds

    Both inputs abstract: ``footholds`` (K, 3) [m] of the
    :class:`~loco_drake.systems.walking_planner.WalkingPlanner`, ``footstep_plan`` the
    ``FootstepPlan``; the output (K, 3) has the plan's rows 0 and 1 (the plan's footholds if
    the shapes differ). Direct feedthrough.
    """

    def __init__(self, model: FootstepPlan) -> None:
        super().__init__()
        self._footholds = self.DeclareAbstractInputPort(
            "footholds", AbstractValue.Make(np.array(model.footholds)))
        self._plan = self.DeclareAbstractInputPort("footstep_plan", AbstractValue.Make(model))
        self.DeclareAbstractOutputPort(
            "footholds", lambda: AbstractValue.Make(np.array(model.footholds)), self._Calc)

    def _Calc(self, context, output) -> None:
        plan = self._plan.Eval(context)
        F = np.array(self._footholds.Eval(context), dtype=float)
        if F.shape != plan.footholds.shape:
            F = np.array(plan.footholds)
        F[:2] = plan.footholds[:2]
        output.set_value(F)
