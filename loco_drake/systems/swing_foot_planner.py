"""Swing-foot planner: sole-frame pose, velocity and acceleration references of both feet,
re-solved at the planner's rate and sampled at the caller's."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from loco_drake.tools.validation import check_positive
from loco_drake.walking.footsteps import FootstepPlan
from loco_drake.walking.gait import check_gait_plan, swing_step
from loco_drake.walking.swing import (
    FootReference,
    FootReferences,
    FootTrajectoryPlanner,
    SwingParams,
    torso_row,
)


class _SwingMemory:
    """Abstract state: the swing ``(trajectory, step)`` of the last update (``None`` before
    the first).

    Immutable (a new one is stored at every update and trajectories are never changed in
    place), so a deep copy, which Drake makes of abstract state around each update,
    returns ``self``.
    """

    __slots__ = ("swing",)

    def __init__(self, swing):
        self.swing = swing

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

    **Update** (a periodic unrestricted update every ``period`` [s], the planner's rate):
    starts each swing at lift-off and re-solves it from its current reference state when
    the target foothold moved (:class:`~loco_drake.walking.swing.FootTrajectoryPlanner`),
    keeping the swing trajectory in the abstract state.

    **Sample** (the outputs, at the caller's rate): the kept trajectory and the stance
    footholds at the Context's time; a swing that started since the last update is sampled
    from its trajectory at lift-off (the one the next update keeps), so lift-off needs no
    update at that instant.  The outputs read ``footholds`` directly (direct feedthrough).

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
        self.period = check_positive("period", period)
        check_gait_plan(plan)
        self._core = FootTrajectoryPlanner(params)
        self._plan_port = self.DeclareAbstractInputPort(
            "footstep_plan", AbstractValue.Make(plan))
        self._footholds_port = self.DeclareAbstractInputPort(
            "footholds", AbstractValue.Make(np.array(plan.footholds)))
        self._memory_index = self.DeclareAbstractState(AbstractValue.Make(_SwingMemory(None)))
        model = self._sample_model(plan)
        self._has_footholds = None  # whether footholds has a value, checked once per run
        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        prerequisites = {self.time_ticket(), self.abstract_state_ticket(self._memory_index),
                         self.input_port_ticket(self._plan_port.get_index()),
                         self.input_port_ticket(self._footholds_port.get_index())}
        # one sample per evaluation, shared by the three outputs
        self._rows_cache = self.DeclareCacheEntry(
            "foot and torso rows at the Context's time",
            ValueProducer(allocate=lambda: AbstractValue.Make(()), calc=self._calc_rows),
            prerequisites)
        rows = {self._rows_cache.ticket()}
        self.DeclareAbstractOutputPort(
            "foot_references", lambda: AbstractValue.Make(model),
            self._calc_references, prerequisites_of_calc=rows)
        self.DeclareVectorOutputPort("foot_reference_vector", 2 * 19, self._calc_feet,
                                     prerequisites_of_calc=rows)
        self.DeclareVectorOutputPort("torso_reference", 7, self._calc_torso,
                                     prerequisites_of_calc=rows)

    def _sample_model(self, plan) -> FootReferences:
        return self._core.references(plan, plan.footholds, plan.start_time, None)

    def _memory(self, context) -> _SwingMemory:
        return context.get_abstract_state(self._memory_index).get_value()

    def _initialize(self, context, state):
        self._has_footholds = self._footholds_port.HasValue(context)
        self._update(context, state)

    def _inputs(self, context):
        """The plan and the footholds (the plan's when unconnected or of another shape)."""
        plan = self._plan_port.Eval(context)
        if self._has_footholds is None:  # an evaluation without the initialization event
            self._has_footholds = self._footholds_port.HasValue(context)
        footholds = self._footholds_port.Eval(context) if self._has_footholds else plan.footholds
        # the planner publishes a new array at each replan and the plan's is read-only:
        # no copy
        footholds = np.asarray(footholds, dtype=float)
        if footholds.shape != plan.footholds.shape:  # e.g. a planner still on an old plan
            footholds = plan.footholds
        return plan, footholds

    def _update(self, context, state):
        plan, footholds = self._inputs(context)
        swing = self._core.update(plan, footholds, context.get_time(), self._memory(context).swing)
        state.get_mutable_abstract_state(self._memory_index).set_value(_SwingMemory(swing))

    def _calc_rows(self, context, value):
        plan, footholds = self._inputs(context)
        t = context.get_time()
        swing = self._memory(context).swing
        k = swing_step(plan, t)
        if k >= 0 and (swing is None or swing[1] != k):  # lifted off since the last update
            swing = self._core.update(plan, footholds, t, None)
        left, right, left_contact, right_contact = self._core.reference_rows(
            plan, footholds, t, swing)
        value.set_value((left, right, left_contact, right_contact, torso_row(left, right)))

    def _calc_feet(self, context, output):
        left, right = self._rows_cache.Eval(context)[:2]
        output.SetFromVector(left + right)

    def _calc_torso(self, context, output):
        output.SetFromVector(self._rows_cache.Eval(context)[4])

    def _calc_references(self, context, output):
        left, right, left_contact, right_contact, _ = self._rows_cache.Eval(context)
        output.set_value(FootReferences(FootReference.from_row(left, left_contact),
                                        FootReference.from_row(right, right_contact)))


def AddSwingFootPlanner(builder, plan, params=None, period=1e-3) -> SwingFootPlanner:
    """Add a :class:`SwingFootPlanner` named ``swing_foot_planner`` to ``builder``."""
    system = builder.AddSystem(SwingFootPlanner(plan, params, period))
    system.set_name("swing_foot_planner")
    return system
