"""Swing-foot planner: sole-frame pose, velocity and acceleration references of both feet."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from loco_drake.tools.validation import check_positive
from loco_drake.walking.footsteps import FootstepPlan
from loco_drake.walking.gait import check_gait_plan
from loco_drake.walking.swing import (
    FootReference,
    FootReferences,
    FootTrajectoryPlanner,
    SwingParams,
    torso_row,
)


class _SwingMemory:
    """Abstract state: the current swing ``(trajectory, step)`` and the contact flags
    ``(left, right)`` of the last update's references.

    Immutable (a new one is stored every tick and trajectories are never changed in place),
    so a deep copy, which Drake makes of abstract state around each update, returns
    ``self``.
    """

    __slots__ = ("contact", "swing")

    def __init__(self, swing, contact: tuple = (True, True)):
        self.swing = swing
        self.contact = contact

    def __deepcopy__(self, memo):
        return self


class SwingFootPlanner(LeafSystem):
    """Polynomial position and quaternion references of the feet (4.14)–(4.17).

    .. pydrake_system::

        name: SwingFootPlanner
        input_ports:
        - footstep_plan
        - footholds (optional)
        output_ports:
        - foot_references
        - foot_reference_vector
        - torso_reference

    ``footstep_plan`` is a ``FootstepPlan``; ``footholds`` the abstract (K, 3) array of
    adjusted footholds from the ``WalkingPlanner`` (the plan's footholds when unconnected).
    A periodic unrestricted update every ``period`` [s] starts each swing at lift-off and
    re-solves it from the current reference state when the target moves
    (:class:`~loco_drake.walking.swing.FootTrajectoryPlanner`) and samples the references at
    the update's time into the discrete state, which the outputs publish until the next
    update (a sample and hold: no direct feedthrough, and the two vector outputs are state
    output ports).

    ``foot_references`` is an abstract :class:`~loco_drake.walking.swing.FootReferences`:
    per foot (``left``, ``right``) the sole frame's ``X_WF`` (``RigidTransform``), spatial
    velocity ``V_WF = [ω; v]`` (6) and acceleration ``A_WF = [ω̇; a]`` (6) in the world,
    and ``in_contact``.  ``foot_reference_vector`` (38) is the same as two rows of 19
    ``[p, ζ(wxyz), v, ω, a, ω̇]`` (left, right), the layout of
    ``loco_drake.wbc.controller.WholeBodyControl``; ``torso_reference`` (7) is ``[ζ; ω]``
    of the upright torso with the mean yaw of the feet.

    Args:
        plan: model value of the footstep plan.
        params: swing parameters (clearance).
        period: update period [s].
    """

    def __init__(self, plan: FootstepPlan, params: SwingParams | None = None,
                 period: float = 1e-3):
        super().__init__()
        check_positive("period", period)
        check_gait_plan(plan)
        self._core = FootTrajectoryPlanner(params)
        self._plan_port = self.DeclareAbstractInputPort(
            "footstep_plan", AbstractValue.Make(plan))
        self._footholds_port = self.DeclareAbstractInputPort(
            "footholds", AbstractValue.Make(np.array(plan.footholds)))
        self._memory_index = self.DeclareAbstractState(AbstractValue.Make(_SwingMemory(None)))
        model = self._sample_model(plan)
        left, right = model.left.to_wbc_vector(), model.right.to_wbc_vector()
        self._feet_index = self.DeclareDiscreteState(np.concatenate([left, right]))
        self._torso_index = self.DeclareDiscreteState(np.array(torso_row(left, right)))
        self._has_footholds = None  # whether footholds has a value, checked once per run
        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        tickets = {self.abstract_state_ticket(self._memory_index),
                   self.discrete_state_ticket(self._feet_index)}
        self.DeclareAbstractOutputPort(
            "foot_references", lambda: AbstractValue.Make(model),
            self._calc_references, prerequisites_of_calc=tickets)
        self.DeclareStateOutputPort("foot_reference_vector", self._feet_index)
        self.DeclareStateOutputPort("torso_reference", self._torso_index)

    def _sample_model(self, plan) -> FootReferences:
        return self._core.references(plan, plan.footholds, plan.start_time, None)

    def _memory(self, context) -> _SwingMemory:
        return context.get_abstract_state(self._memory_index).get_value()

    def _initialize(self, context, state):
        self._has_footholds = self._footholds_port.HasValue(context)
        self._update(context, state)

    def _update(self, context, state):
        plan = self._plan_port.Eval(context)
        if self._has_footholds is None:  # an update without the initialization event
            self._has_footholds = self._footholds_port.HasValue(context)
        footholds = self._footholds_port.Eval(context) if self._has_footholds else plan.footholds
        # the planner publishes a new array every tick and the plan's is read-only: no copy
        footholds = np.asarray(footholds, dtype=float)
        if footholds.shape != plan.footholds.shape:  # e.g. a planner still on an old plan
            footholds = plan.footholds
        t = context.get_time()
        swing = self._core.update(plan, footholds, t, self._memory(context).swing)
        left, right, left_contact, right_contact = self._core.reference_rows(
            plan, footholds, t, swing)
        state.get_mutable_abstract_state(self._memory_index).set_value(
            _SwingMemory(swing, (left_contact, right_contact)))
        discrete = state.get_mutable_discrete_state()
        discrete.set_value(self._feet_index, left + right)
        discrete.set_value(self._torso_index, torso_row(left, right))

    def _calc_references(self, context, output):
        rows = context.get_discrete_state(self._feet_index).get_value().tolist()
        left_contact, right_contact = self._memory(context).contact
        output.set_value(FootReferences(FootReference.from_row(rows[:19], left_contact),
                                        FootReference.from_row(rows[19:], right_contact)))


def AddSwingFootPlanner(builder, plan, params=None, period=1e-3) -> SwingFootPlanner:
    """Add a :class:`SwingFootPlanner` named ``swing_foot_planner`` to ``builder``."""
    system = builder.AddSystem(SwingFootPlanner(plan, params, period))
    system.set_name("swing_foot_planner")
    return system
