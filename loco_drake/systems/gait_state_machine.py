"""Gait state machine of whole-body walking: contact phases from the footstep plan."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from loco_drake.walking.footsteps import FootstepPlan
from loco_drake.walking.gait import GaitPhase, check_gait_plan, contact_flags, gait_phase


class GaitStateMachine(LeafSystem):
    """Contact state and gait phase at the context time (:mod:`loco_drake.walking.gait`).

    .. pydrake_system::

        name: GaitStateMachine
        input_ports:
        - footstep_plan
        output_ports:
        - contact_state
        - gait_phase

    ``footstep_plan`` is a ``FootstepPlan``; ``contact_state`` (2) is ``[left, right]``
    (1 in contact, 0 swinging); ``gait_phase`` is the abstract
    :class:`~loco_drake.walking.gait.GaitPhase` (step index, phase, swing side and progress,
    time in phase).  The gait is a pure function of the plan and the time, so the system has
    no state; both outputs depend directly on ``footstep_plan`` and the time.

    Args:
        plan: a model value of the plan (checked for whole-body walking).
    """

    def __init__(self, plan: FootstepPlan):
        super().__init__()
        check_gait_plan(plan)
        self._plan_port = self.DeclareAbstractInputPort(
            "footstep_plan", AbstractValue.Make(plan))
        prerequisites = {self.input_port_ticket(self._plan_port.get_index()),
                         self.time_ticket()}
        self.DeclareVectorOutputPort("contact_state", BasicVector(2), self._calc_contact,
                                     prerequisites_of_calc=prerequisites)
        self.DeclareAbstractOutputPort(
            "gait_phase", lambda: AbstractValue.Make(gait_phase(plan, 0.0)),
            self._calc_phase, prerequisites_of_calc=prerequisites)

    def _phase(self, context) -> GaitPhase:
        return gait_phase(self._plan_port.Eval(context), context.get_time())

    def _calc_contact(self, context, output):
        output.SetFromVector(contact_flags(self._plan_port.Eval(context), context.get_time()))

    def _calc_phase(self, context, output):
        output.set_value(self._phase(context))


def AddGaitStateMachine(builder, plan: FootstepPlan) -> GaitStateMachine:
    """Add a :class:`GaitStateMachine` named ``gait_state_machine`` to ``builder``."""
    system = builder.AddSystem(GaitStateMachine(plan))
    system.set_name("gait_state_machine")
    return system
