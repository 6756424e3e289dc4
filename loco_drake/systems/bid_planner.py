"""BID planner system for point-mass running (thesis §6.3–6.6, §6.8.1)."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from loco_drake.running.bid_controller import BidRunningController
from loco_drake.running.bid_params import BidPlannerParams
from loco_drake.running.gait_phase import GaitState
from loco_drake.running.run_memory import RunMemory, StanceRecord, stance_leg_force

#: Layout of the ``diagnostics`` output.
DIAGNOSTICS = (
    "time_to_touchdown",  # [s] until the next touch-down
    "touchdown_height",  # absolute z_TD of the next touch-down [m]
    "safeguard_active",  # (6.8) lowers the next touch-down height (0/1)
    "safeguard_ticks",  # ticks with an active safeguard so far
    "failures",  # planning failures so far
    "stance_index",  # current (stance) or upcoming (flight) stance
    "free_foothold_error",  # distance of the free foothold from its target [m]
)


class BidPlanner(LeafSystem):
    """Re-plans the BID preview every tick and commands the point-foot biped.

    .. pydrake_system::

        name: BidPlanner
        input_ports:
        - com_state
        - gait_state
        output_ports:
        - leg_force_desired
        - foot_positions
        - contact
        - aim_points
        - targets
        - gait_timing
        - phase
        - diagnostics

    ``com_state`` is ``[x; ẋ]`` (6) [m, m/s]; ``gait_state`` (3) the
    :class:`~loco_drake.running.gait_phase.GaitState` vector of the gait state machine.
    Every ``params.period`` [s] a periodic unrestricted update runs the pure
    :class:`~loco_drake.running.bid_controller.BidRunningController` (targets from the ``targets``
    source given at construction) and stores its :class:`RunMemory` as abstract state; all
    outputs are computed from that state and the time, so none has direct feedthrough.

    Outputs: ``leg_force_desired`` (6, left/right [N]): the frozen stance profile's
    ``F_ext,des(t)`` (6.45) at the current time for the stance leg, projected onto the leg
    (6.46) unless ``params.project_to_leg`` is False; ``foot_positions`` (6 [m]): the stance
    foot on its foothold, airborne feet moving to their aim points; ``contact`` (2);
    ``aim_points`` (6): the next two foot aim points (6.42) [m]; ``targets`` (3 N): the
    previewed targets [m]; ``gait_timing`` (2): ``[z_TD, T_s]`` for the gait state machine;
    ``phase`` (1): 0 flight, 1 stance; ``diagnostics``: see :data:`DIAGNOSTICS`.
    """

    def __init__(self, params: BidPlannerParams, targets, initial_com_state, initial_feet) -> None:
        super().__init__()
        self._params = params
        self._controller = BidRunningController(params, targets)
        self._com_port = self.DeclareVectorInputPort("com_state", 6)
        self._gait_port = self.DeclareVectorInputPort("gait_state", 3)
        memory = self._controller.initial_memory(initial_com_state, initial_feet)
        self._memory_index = self.DeclareAbstractState(AbstractValue.Make(memory))
        self.DeclarePeriodicUnrestrictedUpdateEvent(params.period, 0.0, self._Update)
        state_ticket = {self.abstract_state_ticket(self._memory_index)}
        time_ticket = state_ticket | {self.time_ticket()}
        n = params.num_stances
        for name, size, calc, tickets in (
            ("leg_force_desired", 6, self._CalcLegForce, time_ticket),
            ("foot_positions", 6, lambda m: m.feet.reshape(6), state_ticket),
            ("contact", 2, lambda m: m.contact, state_ticket),
            ("aim_points", 6, lambda m: m.aim.reshape(6), state_ticket),
            ("targets", 3 * n, self._targets, state_ticket),
            ("gait_timing", 2, lambda m: m.gait_timing, state_ticket),
            ("phase", 1, lambda m: [max(m.phase, 0)], state_ticket),
            ("diagnostics", len(DIAGNOSTICS), self._diagnostics, state_ticket),
        ):
            self.DeclareVectorOutputPort(
                name, BasicVector(size), self._make_calc(calc, name), prerequisites_of_calc=tickets
            )

    @property
    def params(self) -> BidPlannerParams:
        """The controller parameters."""
        return self._params

    def memory(self, context) -> RunMemory:
        """The controller memory stored in this system's ``context``."""
        return context.get_abstract_state(self._memory_index).get_value()

    def stance_records(self, context) -> list[StanceRecord]:
        """One :class:`StanceRecord` per touch-down so far."""
        return list(self.memory(context).records)

    def _Update(self, context, state) -> None:
        gait = GaitState.from_vector(self._gait_port.Eval(context))
        new = self._controller.step(
            self.memory(context), context.get_time(), self._com_port.Eval(context), gait
        )
        state.get_mutable_abstract_state(self._memory_index).set_value(new)

    def _make_calc(self, fn, name):
        if name == "leg_force_desired":
            return fn

        def calc(context, output):
            output.SetFromVector(np.asarray(fn(self.memory(context)), dtype=float))

        return calc

    def _CalcLegForce(self, context, output) -> None:
        memory = self.memory(context)
        force = stance_leg_force(
            memory, context.get_time(), self._params.mass, self._params.project_to_leg
        )
        out = np.zeros(6)
        if memory.contact[0] > 0.5:
            out[:3] = force
        elif memory.contact[1] > 0.5:
            out[3:] = force
        output.SetFromVector(out)

    def _targets(self, memory: RunMemory) -> np.ndarray:
        n = self._params.num_stances
        return np.zeros(3 * n) if memory.targets is None else memory.targets.reshape(3 * n)

    def _diagnostics(self, memory: RunMemory) -> np.ndarray:
        plan = memory.plan
        if plan is None:
            return np.zeros(len(DIAGNOSTICS))
        k = plan.free_index
        error = 0.0
        if memory.targets is not None:
            error = float(np.linalg.norm(plan.footholds[k, :2] - memory.targets[k, :2]))
        return np.array(
            [
                max(plan.time_to_touchdown - (0.0), 0.0),
                memory.gait_timing[0],
                float(plan.safeguard_active[k]),
                memory.safeguard_ticks,
                memory.failures,
                memory.index,
                error,
            ],
            dtype=float,
        )


def AddBidPlanner(
    builder, params: BidPlannerParams, targets, initial_com_state, initial_feet
) -> BidPlanner:
    """Add a :class:`BidPlanner` named ``bid_planner`` to ``builder``."""
    planner = builder.AddSystem(BidPlanner(params, targets, initial_com_state, initial_feet))
    planner.set_name("bid_planner")
    return planner
