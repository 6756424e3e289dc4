"""Swing-foot planner: sole-frame pose, velocity and acceleration references of both feet."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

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
    """Abstract state: the current swing ``(trajectory, step)``, the footholds and plan used.

    Immutable (a new one is stored every tick, trajectories are never changed in place and
    the footholds array is read-only), so a deep copy, which Drake makes of abstract state
    around each update, returns ``self``.
    """

    __slots__ = ("footholds", "plan", "swing")

    def __init__(self, swing, footholds: np.ndarray, plan: FootstepPlan):
        footholds.flags.writeable = False
        self.swing = swing
        self.footholds = footholds
        self.plan = plan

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
    (:class:`~loco_drake.walking.swing.FootTrajectoryPlanner`); the outputs sample the stored
    trajectory at the context time (no direct feedthrough from the inputs), through one
    cache entry of float rows per tick.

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
        memory = _SwingMemory(None, np.array(plan.footholds), plan)
        self._memory_index = self.DeclareAbstractState(AbstractValue.Make(memory))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._update)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        prerequisites = {self.abstract_state_ticket(self._memory_index), self.time_ticket()}
        # the rows of both feet and the torso, computed once per tick for all three outputs
        self._rows_cache = self.DeclareCacheEntry(
            "foot_reference_rows",
            ValueProducer(allocate=lambda: AbstractValue.Make(None), calc=self._calc_rows),
            prerequisites_of_calc=prerequisites)
        cache = {self._rows_cache.ticket()}
        self.DeclareAbstractOutputPort(
            "foot_references", lambda: AbstractValue.Make(self._sample_model(plan)),
            self._calc_references, prerequisites_of_calc=cache)
        self.DeclareVectorOutputPort("foot_reference_vector", BasicVector(38),
                                     self._calc_vector, prerequisites_of_calc=cache)
        self.DeclareVectorOutputPort("torso_reference", BasicVector(7), self._calc_torso,
                                     prerequisites_of_calc=cache)

    def _sample_model(self, plan) -> FootReferences:
        return self._core.references(plan, plan.footholds, plan.start_time, None)

    def _memory(self, context) -> _SwingMemory:
        return context.get_abstract_state(self._memory_index).get_value()

    def _update(self, context, state):
        plan = self._plan_port.Eval(context)
        footholds = (self._footholds_port.Eval(context)
                     if self._footholds_port.HasValue(context) else plan.footholds)
        # the planner publishes a new array every tick and the plan's is read-only: no copy
        footholds = np.asarray(footholds, dtype=float)
        if footholds.shape != plan.footholds.shape:  # e.g. a planner still on an old plan
            footholds = plan.footholds
        swing = self._core.update(plan, footholds, context.get_time(),
                                  self._memory(context).swing)
        state.get_mutable_abstract_state(self._memory_index).set_value(
            _SwingMemory(swing, footholds, plan))

    def _calc_rows(self, context, value):
        """``(left + right rows (38 floats), torso (7), left_in_contact, right_in_contact)``."""
        m = self._memory(context)
        left, right, left_contact, right_contact = self._core.reference_rows(
            m.plan, m.footholds, context.get_time(), m.swing)
        value.set_value((left + right, torso_row(left, right), left_contact, right_contact))

    def _calc_references(self, context, output):
        rows, _, left_contact, right_contact = self._rows_cache.Eval(context)
        output.set_value(FootReferences(FootReference.from_row(rows[:19], left_contact),
                                        FootReference.from_row(rows[19:], right_contact)))

    def _calc_vector(self, context, output):
        output.SetFromVector(self._rows_cache.Eval(context)[0])

    def _calc_torso(self, context, output):
        output.SetFromVector(self._rows_cache.Eval(context)[1])


def AddSwingFootPlanner(builder, plan, params=None, period=1e-3) -> SwingFootPlanner:
    """Add a :class:`SwingFootPlanner` named ``swing_foot_planner`` to ``builder``."""
    system = builder.AddSystem(SwingFootPlanner(plan, params, period))
    system.set_name("swing_foot_planner")
    return system
