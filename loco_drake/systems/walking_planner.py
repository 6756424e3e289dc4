"""DCM walking planner of the whole-body walk: references, step adjustment, CoM force."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from loco_drake.tools.validation import check_positive
from loco_drake.walking.footsteps import FootstepPlan
from loco_drake.walking.gait import check_gait_plan
from loco_drake.walking.tracking import desired_external_force_xyz
from loco_drake.walking.walking_plan import WalkingDcmPlanner, WalkingPlanParams


class _PlannerMemory:
    """Abstract state: footholds of the last tick (executed, adjusted, planned) and outputs.

    Immutable (a new one is stored every tick and the footholds array is read-only), so a
    deep copy, which Drake makes of abstract state around each update, returns ``self``.
    """

    __slots__ = ("footholds", "updated", "vectors")

    def __init__(self, footholds: np.ndarray, vectors: dict, updated: bool = True):
        footholds.flags.writeable = False
        self.footholds = footholds
        self.vectors = vectors  # output name -> list of floats
        self.updated = updated  # False: footholds are the model plan's, not yet executed

    def __deepcopy__(self, memo):
        return self


_VECTOR_OUTPUTS = (("com_force_desired", 3), ("dcm", 3), ("dcm_reference", 3),
                   ("vrp_reference", 3), ("ecmp_reference", 3), ("step_index", 1))


class WalkingPlanner(LeafSystem):
    """Replans the DCM every tick, adjusts the next foothold and computes the CoM force.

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
    unconnected).  Every ``period`` [s] a periodic unrestricted update runs
    :meth:`~loco_drake.walking.walking_plan.WalkingDcmPlanner.update`
    (step adjustment against the leaning-shifted reference ``ξ_ref - (b²/m) F̂``, (5.79)) and
    the leaning force law (5.86)

        ``F_ext,des = (m/b²)(x - r_vrp,ref - (1 + b k_ξ)(ξ - ξ_ref)) - m g_vec
        - (1 + b k_ξ) F̂``,

    and stores the results in the abstract state, which the outputs publish (no direct
    feedthrough).  ``com_force_desired`` (3) [N] is ``F_ext,des``; ``dcm``,
    ``dcm_reference``, ``vrp_reference``, ``ecmp_reference`` (3 each) [m];
    ``footholds`` an abstract, read-only (K, 3) array [m] (executed, the adjusted next one,
    planned ones after it); ``step_index`` (1).

    Args:
        params: planner parameters (``k_xi`` is the tracking gain).
        mass: robot mass [kg].
        plan: model value of the footstep plan.
        ground_height: ``h(x, y)`` [m] for adjusted footholds (None: planned heights).
        period: update period [s].
    """

    def __init__(self, params: WalkingPlanParams, mass: float, plan: FootstepPlan,
                 ground_height=None, period: float = 1e-3):
        super().__init__()
        check_positive("period", period)
        self._mass = check_positive("mass", mass)
        check_gait_plan(plan)
        self._core = WalkingDcmPlanner(params, ground_height)
        self._params = params
        self._com_port = self.DeclareVectorInputPort("com_state", 6)
        self._plan_port = self.DeclareAbstractInputPort(
            "footstep_plan", AbstractValue.Make(plan))
        self._fhat_port = self.DeclareVectorInputPort("perturbation_estimate", 3)
        zeros = {name: [0.0] * size for name, size in _VECTOR_OUTPUTS}
        memory = _PlannerMemory(np.array(plan.footholds), zeros, updated=False)
        self._memory_index = self.DeclareAbstractState(AbstractValue.Make(memory))
        self._has_fhat = None  # whether perturbation_estimate has a value, once per run
        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        ticket = {self.abstract_state_ticket(self._memory_index)}
        for name, size in _VECTOR_OUTPUTS:
            self.DeclareVectorOutputPort(name, BasicVector(size), self._make_calc(name),
                                         prerequisites_of_calc=ticket)
        self.DeclareAbstractOutputPort(
            "footholds", lambda: AbstractValue.Make(np.array(plan.footholds)),
            self._calc_footholds, prerequisites_of_calc=ticket)

    @property
    def core(self) -> WalkingDcmPlanner:
        """The pure planner."""
        return self._core

    def _memory(self, context) -> _PlannerMemory:
        return context.get_abstract_state(self._memory_index).get_value()

    def _initialize(self, context, state):
        self._has_fhat = self._fhat_port.HasValue(context)
        self._update(context, state)

    def _update(self, context, state):
        plan = self._plan_port.Eval(context)
        com = self._com_port.Eval(context).tolist()
        if self._has_fhat is None:  # an update without the initialization event
            self._has_fhat = self._fhat_port.HasValue(context)
        f_hat = self._fhat_port.Eval(context).tolist() if self._has_fhat else None
        b, m, p = self._core.b, self._mass, self._params
        x = com[:3]
        xi = [com[i] + b * com[i + 3] for i in range(3)]  # (5.20)
        # leaning: track ξ_ref - (b²/m) F̂ (5.79)
        shift = None if f_hat is None else [0.0 - (b * b / m) * f for f in f_hat]
        memory = self._memory(context)
        previous = memory.footholds if memory.updated else np.zeros((0, 3))
        ref = self._core.update(plan, context.get_time(), previous, xi, shift)
        force = desired_external_force_xyz(x, xi, ref.dcm.tolist(), ref.vrp.tolist(), b,
                                           p.k_xi, m, p.gravity, f_perturb=f_hat)
        vectors = {"com_force_desired": force, "dcm": xi, "dcm_reference": ref.dcm.tolist(),
                   "vrp_reference": ref.vrp.tolist(), "ecmp_reference": ref.ecmp.tolist(),
                   "step_index": [float(ref.step_index)]}
        state.get_mutable_abstract_state(self._memory_index).set_value(
            _PlannerMemory(ref.footholds, vectors))

    def _make_calc(self, name):
        def calc(context, output):
            output.SetFromVector(self._memory(context).vectors[name])
        return calc

    def _calc_footholds(self, context, output):
        output.set_value(self._memory(context).footholds)  # read-only: shared, not copied

    def footholds(self, context) -> np.ndarray:
        """Footholds of the last update (K, 3) [m]."""
        return self._memory(context).footholds.copy()


def AddWalkingPlanner(builder, params, mass, plan, ground_height=None, period=1e-3):
    """Add a :class:`WalkingPlanner` named ``walking_planner`` to ``builder``."""
    system = builder.AddSystem(WalkingPlanner(params, mass, plan, ground_height, period))
    system.set_name("walking_planner")
    return system
