"""DCM walking planner of the whole-body walk: replans and step adjustment at its own rate,
references and CoM force sampled from the held plan."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from loco_drake.tools.validation import check_positive
from loco_drake.walking.footsteps import FootstepPlan
from loco_drake.walking.gait import check_gait_plan
from loco_drake.walking.tracking import desired_external_force_xyz
from loco_drake.walking.walking_plan import WalkingDcmPlanner, WalkingPlanParams


class _PlannerMemory:
    """Abstract state: the last replan's footholds (executed, adjusted, planned) and plan.

    Immutable (a new one is stored at every replan and the footholds array is read-only),
    so a deep copy, which Drake makes of abstract state around each update, returns
    ``self``.
    """

    __slots__ = ("footholds", "plan", "plan_start", "updated")

    def __init__(self, footholds: np.ndarray, plan=None, plan_start: float = 0.0,
                 updated: bool = True):
        footholds.flags.writeable = False
        self.footholds = footholds
        self.plan = plan  # the DcmPlan of the replan (None: not replanned yet)
        self.plan_start = plan_start  # [s] global time of the plan's time 0
        self.updated = updated  # False: footholds are the model plan's, not yet executed

    def __deepcopy__(self, memo):
        return self


_VECTOR_OUTPUTS = (("com_force_desired", 3), ("dcm", 3), ("dcm_reference", 3),
                   ("vrp_reference", 3), ("ecmp_reference", 3), ("step_index", 1))


class WalkingPlanner(LeafSystem):
    """Replans the DCM at its own rate, adjusts the next foothold, and samples the plan and
    computes the CoM force every evaluation.

    .. pydrake_system::

        name: WalkingPlanner
        input_ports:
        - com_state
        - footstep_plan
        - perturbation_estimate (optional)
        output_ports:
        - com_force_desired
        - dcm
        - dcm_reference
        - vrp_reference
        - ecmp_reference
        - footholds
        - step_index

    ``com_state`` is ``[x; ẋ]`` (6) of the CoM in the world [m, m/s]; ``footstep_plan`` a
    ``FootstepPlan``; ``perturbation_estimate`` the observer's ``F̂`` [N] (zero when
    unconnected).

    **Replan** (a periodic unrestricted update every ``period`` [s], the planner's natural
    rate): :meth:`~loco_drake.walking.walking_plan.WalkingDcmPlanner.update` merges the
    executed footholds, adjusts the next one in single support against the
    leaning-shifted reference ``ξ_ref - (b²/m) F̂`` (5.64)–(5.67), (5.79), and stores the
    footholds and the receding-preview DCM plan over them in the abstract state.

    **Sample** (the outputs, at the caller's rate, e.g. every control tick): the stored
    plan is closed form over its whole preview, so its references at the Context's time
    are exact between replans, across touch-downs and lift-offs (the footholds it was
    planned on are the ones the next replan freezes).  The leaning force law (5.86)

        ``F_ext,des = (m/b²)(x - r_vrp,ref - (1 + b k_ξ)(ξ - ξ_ref)) - m g_vec
        - (1 + b k_ξ) F̂``

    uses this evaluation's CoM state and ``F̂`` (direct feedthrough from ``com_state`` and
    ``perturbation_estimate`` to ``com_force_desired`` and ``dcm``).  A replan period equal
    to the control period recovers replanning every tick.  ``com_force_desired``, the output
    read every control tick, is one calculation of its own; the other vector outputs, read
    at the logs' rate, share one sample per evaluation.

    ``com_force_desired`` (3) [N] is ``F_ext,des``; ``dcm`` the measured ``ξ = x + b ẋ``
    (5.20), ``dcm_reference``, ``vrp_reference``, ``ecmp_reference`` (3 each) [m];
    ``footholds`` an abstract, read-only (K, 3) array [m] (executed, the adjusted next one,
    planned ones after it, as of the last replan); ``step_index`` (1) the step active at the
    Context's time.

    Args:
        params: planner parameters (``k_xi`` is the tracking gain).
        mass: robot mass [kg].
        plan: model value of the footstep plan.
        ground_height: ``h(x, y)`` [m] for adjusted footholds (None: planned heights).
        period: replan period [s].
    """

    def __init__(self, params: WalkingPlanParams, mass: float, plan: FootstepPlan,
                 ground_height=None, period: float = 1e-3):
        super().__init__()
        self.period = check_positive("period", period)
        self._mass = check_positive("mass", mass)
        check_gait_plan(plan)
        self._core = WalkingDcmPlanner(params, ground_height)
        self._params = params
        self._com_port = self.DeclareVectorInputPort("com_state", 6)
        self._plan_port = self.DeclareAbstractInputPort(
            "footstep_plan", AbstractValue.Make(plan))
        self._fhat_port = self.DeclareVectorInputPort("perturbation_estimate", 3)
        memory = _PlannerMemory(np.array(plan.footholds), updated=False)
        self._memory_index = self.DeclareAbstractState(AbstractValue.Make(memory))
        self._has_fhat = None  # whether perturbation_estimate has a value, once per run
        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._replan)
        state = self.abstract_state_ticket(self._memory_index)
        inputs = {self.input_port_ticket(port.get_index())
                  for port in (self._com_port, self._plan_port, self._fhat_port)}
        # one sample per evaluation, shared by the vector outputs but the force
        self._sample_cache = self.DeclareCacheEntry(
            "references at the Context's time",
            ValueProducer(allocate=lambda: AbstractValue.Make({}), calc=self._calc_sample),
            {self.time_ticket(), state} | inputs)
        sample = {self._sample_cache.ticket()}
        for name, size in _VECTOR_OUTPUTS:
            if name == "com_force_desired":
                # the one output read every control tick: computed by its own calculation,
                # one callback without the shared sample (which the logs' reads build)
                self.DeclareVectorOutputPort(name, BasicVector(size), self._calc_force,
                                             prerequisites_of_calc={self.time_ticket(), state}
                                             | inputs)
            else:
                self.DeclareVectorOutputPort(name, BasicVector(size), self._make_calc(name),
                                             prerequisites_of_calc=sample)
        self.DeclareAbstractOutputPort(
            "footholds", lambda: AbstractValue.Make(np.array(plan.footholds)),
            self._calc_footholds, prerequisites_of_calc={state})

    @property
    def core(self) -> WalkingDcmPlanner:
        """The pure planner."""
        return self._core

    def _memory(self, context) -> _PlannerMemory:
        return context.get_abstract_state(self._memory_index).get_value()

    def _initialize(self, context, state):
        self._has_fhat = self._fhat_port.HasValue(context)
        self._replan(context, state)

    def _perturbation(self, context):
        if self._has_fhat is None:  # an evaluation without the initialization event
            self._has_fhat = self._fhat_port.HasValue(context)
        return self._fhat_port.Eval(context).tolist() if self._has_fhat else None

    def _dcm(self, context) -> list:
        """Measured DCM ``ξ = x + b ẋ`` (5.20) [m] and the CoM position [m]."""
        com = self._com_port.Eval(context).tolist()
        b = self._core.b
        return [com[i] + b * com[i + 3] for i in range(3)], com[:3]

    def _replan(self, context, state):
        plan = self._plan_port.Eval(context)
        xi, _ = self._dcm(context)
        f_hat = self._perturbation(context)
        b, m = self._core.b, self._mass
        # leaning: track ξ_ref - (b²/m) F̂ (5.79)
        shift = None if f_hat is None else [0.0 - (b * b / m) * f for f in f_hat]
        memory = self._memory(context)
        previous = memory.footholds if memory.updated else np.zeros((0, 3))
        ref = self._core.update(plan, context.get_time(), previous, xi, shift)
        state.get_mutable_abstract_state(self._memory_index).set_value(
            _PlannerMemory(ref.footholds, ref.plan, ref.plan_start))

    def _reference(self, context, t: float) -> tuple:
        """``(ξ_ref, r_vrp,ref)`` [m] of the held plan at ``t`` [s], as float tuples."""
        memory = self._memory(context)
        if memory.plan is None:  # not replanned yet (no initialization event ran)
            ref = self._core.reference(self._plan_port.Eval(context), t, memory.footholds)
            dcm_plan, plan_start = ref.plan, ref.plan_start
        else:
            dcm_plan, plan_start = memory.plan, memory.plan_start
        dcm_ref, _rate, vrp = dcm_plan.sample_floats(t - plan_start)
        return dcm_ref, vrp

    def _force(self, context, xi, x, dcm_ref, vrp) -> list:
        """The leaning force law (5.86) [N] at this evaluation's CoM state and ``F̂``."""
        p = self._params
        return desired_external_force_xyz(x, xi, dcm_ref, vrp, self._core.b, p.k_xi,
                                          self._mass, p.gravity,
                                          f_perturb=self._perturbation(context))

    def _calc_force(self, context, output):
        dcm_ref, vrp = self._reference(context, context.get_time())
        xi, x = self._dcm(context)
        output.SetFromVector(self._force(context, xi, x, dcm_ref, vrp))

    def _calc_sample(self, context, value):
        """The references of every output but the force (read at the logs' rate)."""
        t = context.get_time()
        dcm_ref, vrp = self._reference(context, t)
        xi, _x = self._dcm(context)
        p = self._params
        value.set_value({
            "dcm": xi, "dcm_reference": dcm_ref, "vrp_reference": vrp,
            "ecmp_reference": (vrp[0], vrp[1], vrp[2] - p.dz_vrp),
            "step_index": (float(self._plan_port.Eval(context).step_index(t)),)})

    def _make_calc(self, name):
        cache = self._sample_cache

        def calc(context, output):
            output.SetFromVector(cache.Eval(context)[name])
        return calc

    def _calc_footholds(self, context, output):
        output.set_value(self._memory(context).footholds)  # read-only: shared, not copied

    def footholds(self, context) -> np.ndarray:
        """Footholds of the last replan (K, 3) [m]."""
        return self._memory(context).footholds.copy()


def AddWalkingPlanner(builder, params, mass, plan, ground_height=None, period=1e-3):
    """Add a :class:`WalkingPlanner` named ``walking_planner`` to ``builder``."""
    system = builder.AddSystem(WalkingPlanner(params, mass, plan, ground_height, period))
    system.set_name("walking_planner")
    return system
