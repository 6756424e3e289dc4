"""Swing-foot planner: sole-frame pose, velocity and acceleration references of both feet."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from loco_drake.tools.validation import check_positive
from loco_drake.walking.footsteps import FootstepPlan
from loco_drake.walking.gait import check_gait_plan
from loco_drake.walking.swing import FootReferences, FootTrajectoryPlanner, SwingParams


class _SwingMemory:
    """Abstract state: the current swing ``(trajectory, step)``, the footholds and plan used."""

    __slots__ = ("footholds", "plan", "swing")

    def __init__(self, swing, footholds: np.ndarray, plan: FootstepPlan):
        self.swing = swing
        self.footholds = footholds
        self.plan = plan

    def __deepcopy__(self, memo):
        return _SwingMemory(self.swing, self.footholds.copy(), self.plan)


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
    trajectory at the context time (no direct feedthrough from the inputs).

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
        self._references_cache = self.DeclareCacheEntry(
            "foot_references",
            ValueProducer(allocate=lambda: AbstractValue.Make(self._sample_model(plan)),
                          calc=self._calc_references_cache),
            prerequisites_of_calc=prerequisites)
        cache = {self._references_cache.ticket()}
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
        footholds = np.array(footholds, dtype=float)
        if footholds.shape != plan.footholds.shape:  # e.g. a planner still on an old plan
            footholds = np.array(plan.footholds)
        swing = self._core.update(plan, footholds, context.get_time(),
                                  self._memory(context).swing)
        state.get_mutable_abstract_state(self._memory_index).set_value(
            _SwingMemory(swing, footholds, plan))

    def _calc_references_cache(self, context, value):
        m = self._memory(context)
        value.set_value(self._core.references(m.plan, m.footholds, context.get_time(),
                                              m.swing))

    def _references(self, context) -> FootReferences:
        return self._references_cache.Eval(context)

    def _calc_references(self, context, output):
        output.set_value(self._references(context))

    def _calc_vector(self, context, output):
        output.SetFromVector(self._references(context).to_wbc_array().reshape(-1))

    def _calc_torso(self, context, output):
        output.SetFromVector(self._references(context).torso().to_wbc_vector())


def AddSwingFootPlanner(builder, plan, params=None, period=1e-3) -> SwingFootPlanner:
    """Add a :class:`SwingFootPlanner` named ``swing_foot_planner`` to ``builder``."""
    system = builder.AddSystem(SwingFootPlanner(plan, params, period))
    system.set_name("swing_foot_planner")
    return system
