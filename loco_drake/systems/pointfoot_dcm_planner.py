"""DCM planner and tracking controller for the point-foot biped (thesis §5.4.1)."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from loco_drake.tools.validation import check_positive
from loco_drake.walking.footsteps import LEFT, FootstepPlan
from loco_drake.walking.pointfoot_walking import (
    PointFootWalkingController,
    PointFootWalkingParams,
)

#: Height of the swing foot's arc above the line between its footholds [m] (visual only).
SWING_HEIGHT = 0.08


class _PlannerMemory:
    """Abstract state: executed/adjusted footholds and the latest tick's result."""

    def __init__(self, footholds: np.ndarray, output=None, feet=None, leg_forces=None,
                 contact=None):
        self.footholds = footholds
        self.output = output
        self.feet = np.zeros(6) if feet is None else feet
        self.leg_forces = np.zeros(6) if leg_forces is None else leg_forces
        self.contact = np.zeros(2) if contact is None else contact

    def __deepcopy__(self, memo):
        return _PlannerMemory(self.footholds.copy(), self.output, self.feet, self.leg_forces,
                              self.contact)


class PointFootDcmPlanner(LeafSystem):
    """Replans the DCM over a receding preview every tick, tracks it and adjusts steps.

    .. pydrake_system::

        name: PointFootDcmPlanner
        input_ports:
        - com_state
        - footstep_plan
        - perturbation_estimate (optional)
        output_ports:
        - leg_force_desired
        - foot_positions
        - contact
        - dcm
        - dcm_reference
        - vrp_reference
        - ecmp_desired
        - ecmp_feasible
        - step_index

    ``com_state`` is ``[x; ẋ]`` (6) [m, m/s]; ``footstep_plan`` a ``FootstepPlan``;
    ``perturbation_estimate`` the observer's ``F̂`` [N] (zero when unconnected).  Every
    ``period`` [s] a periodic unrestricted update runs the pure
    :class:`~loco_drake.walking.pointfoot_walking.PointFootWalkingController` and stores its
    result, which the outputs publish (no direct feedthrough).  ``leg_force_desired`` (6) is
    the force each leg should exert on the CoM (left, right) [N]; ``foot_positions`` (6) the
    left and right foot positions [m], the swing foot travelling on an arc to its (adjusted)
    target; ``contact`` (2) marks the stance foot.
    """

    def __init__(self, params: PointFootWalkingParams, ground_height, plan: FootstepPlan,
                 period: float = 1e-3):
        super().__init__()
        check_positive("period", period)
        self._controller = PointFootWalkingController(params, ground_height)
        self._state_port = self.DeclareVectorInputPort("com_state", 6)
        self._plan_port = self.DeclareAbstractInputPort(
            "footstep_plan", AbstractValue.Make(plan)
        )
        self._fhat_port = self.DeclareVectorInputPort("perturbation_estimate", 3)
        memory = _PlannerMemory(np.array(plan.footholds, dtype=float))
        self._memory_index = self.DeclareAbstractState(AbstractValue.Make(memory))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        self.DeclareInitializationUnrestrictedUpdateEvent(self._update)
        for name, size, fn in (
            ("leg_force_desired", 6, None),
            ("foot_positions", 6, None),
            ("contact", 2, None),
            ("dcm", 3, lambda o: o.dcm),
            ("dcm_reference", 3, lambda o: o.dcm_ref),
            ("vrp_reference", 3, lambda o: o.vrp_ref),
            ("ecmp_desired", 3, lambda o: o.ecmp_desired),
            ("ecmp_feasible", 3, lambda o: o.ecmp_feasible),
            ("step_index", 1, lambda o: [o.step_index]),
        ):
            self.DeclareVectorOutputPort(
                name, BasicVector(size), self._make_output(name, fn),
                prerequisites_of_calc={self.abstract_state_ticket(self._memory_index)},
            )

    def _memory(self, context) -> _PlannerMemory:
        return context.get_abstract_state(self._memory_index).get_value()

    def _update(self, context, state):
        plan = self._plan_port.Eval(context)
        com = self._state_port.Eval(context)
        fhat = self._fhat_port.Eval(context) if self._fhat_port.HasValue(context) else None
        previous = self._memory(context)
        footholds = previous.footholds.copy()
        out = self._controller.control(plan, context.get_time(), com[:3], com[3:], footholds,
                                       fhat)
        left, right = self._foot_positions(plan, context.get_time(), out, footholds)
        stance_left = plan.sides[out.step_index] == LEFT
        leg_forces = np.zeros(6)
        leg_forces[(0 if stance_left else 3):(3 if stance_left else 6)] = out.leg_force
        contact = np.array([1.0, 0.0]) if stance_left else np.array([0.0, 1.0])
        state.get_mutable_abstract_state(self._memory_index).set_value(
            _PlannerMemory(footholds, out, np.concatenate([left, right]), leg_forces, contact)
        )

    def _foot_positions(self, plan: FootstepPlan, t, out, footholds):
        """Stance foot on its foothold; swing foot on an arc from its last foothold."""
        k = out.step_index
        stance_left = plan.sides[k] == LEFT
        if k + 1 < plan.num_steps:
            start = footholds[k - 1] if k >= 1 else footholds[k + 1]
            s = np.clip((t - plan.step_start(k)) / plan.step_time, 0.0, 1.0)
            swing = (1 - s) * start + s * out.next_foothold
            swing = swing + [0.0, 0.0, SWING_HEIGHT * np.sin(np.pi * s)]
        else:
            swing = footholds[k - 1]
        stance = out.stance_foot
        return (stance, swing) if stance_left else (swing, stance)

    def _make_output(self, name, fn):
        attribute = {"leg_force_desired": "leg_forces", "foot_positions": "feet",
                     "contact": "contact"}.get(name)

        def calc(context, output):
            memory = self._memory(context)
            if attribute is not None:
                output.SetFromVector(getattr(memory, attribute))
            elif memory.output is None:
                output.SetFromVector(np.zeros(output.size()))
            else:
                output.SetFromVector(np.asarray(fn(memory.output), dtype=float))
        return calc

    def executed_footholds(self, context) -> np.ndarray:
        """The executed/adjusted footholds so far (K, 3) [m]."""
        return self._memory(context).footholds.copy()


def AddPointFootDcmPlanner(builder, params, ground_height, plan, period=1e-3):
    """Add a :class:`PointFootDcmPlanner` named ``dcm_planner`` to ``builder``."""
    planner = builder.AddSystem(PointFootDcmPlanner(params, ground_height, plan, period))
    planner.set_name("dcm_planner")
    return planner
