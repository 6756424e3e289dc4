"""Which gait drives the whole-body QP: walking in, BID running, or walking out.

:class:`GaitModeSwitch` holds the gait mode (:func:`~loco_drake.running.transitions.next_gait_mode`)
in its discrete state and passes the four task inputs of the single
:class:`~loco_drake.systems.whole_body_controller.WholeBodyController` — desired CoM force,
contact state, sole references and torso reference — from the chain of the current mode. It
also switches the running gait on (the launch) and off (the hand-over).
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from loco_drake.running.transitions import MODE_NAMES, RUN, WALK_IN, next_gait_mode
from loco_drake.tools.validation import check_nonnegative, check_positive
from loco_drake.wbc.controller import FOOT_REFERENCE_SIZE

#: The controller inputs that are switched, with their sizes.
SIGNALS = (("com_force_desired", 3), ("contact_state", 2),
           ("foot_references", 2 * FOOT_REFERENCE_SIZE), ("torso_reference", 7))


class GaitModeSwitch(LeafSystem):
    """Selects the walking-in, running or walking-out references for the QP.

    .. pydrake_system::

        name: GaitModeSwitch
        input_ports:
        - walk_in_com_force_desired
        - walk_in_contact_state
        - walk_in_foot_references
        - walk_in_torso_reference
        - run_com_force_desired
        - run_contact_state
        - run_foot_references
        - run_torso_reference
        - walk_out_com_force_desired
        - walk_out_contact_state
        - walk_out_foot_references
        - walk_out_torso_reference
        - handover_time
        output_ports:
        - com_force_desired
        - contact_state
        - foot_references
        - torso_reference
        - running_enabled
        - mode

    ``handover_time`` (1) [s] is the running touch-down chosen for the hand-over (NaN before
    it). Discrete state: the mode (0 walk in, 1 run, 2 walk out), advanced every ``period``
    [s]. The four task outputs copy the inputs of the current mode's chain (direct
    feedthrough from those inputs only; every chain publishes from its state, so the loop
    through the QP is not algebraic); ``mode`` (1) comes from the state; ``running_enabled``
    (1) is on while running and from ``lag`` before the launch time (so that the running
    chain has planned its first stance when the QP takes its references).

    Args:
        launch_time: the first BID stance begins here [s] (a walking single support).
        period: update period [s].
        lag: the walking-out chain takes over this long after the hand-over [s].
    """

    def __init__(self, launch_time: float, period: float = 1e-3, lag: float = 3e-3) -> None:
        super().__init__()
        self.launch_time = check_nonnegative("launch_time", launch_time)
        check_positive("period", period)
        self.lag = check_nonnegative("lag", lag)
        self._inputs = {}
        for chain in MODE_NAMES:
            for name, size in SIGNALS:
                self._inputs[chain, name] = self.DeclareVectorInputPort(f"{chain}_{name}", size)
        self._handover_port = self.DeclareVectorInputPort("handover_time", 1)
        self._mode_index = self.DeclareDiscreteState(np.array([float(WALK_IN)]))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._Update)
        mode_ticket = {self.discrete_state_ticket(self._mode_index)}
        for name, size in SIGNALS:
            tickets = mode_ticket | {self._inputs[c, name].ticket() for c in MODE_NAMES}
            self.DeclareVectorOutputPort(name, BasicVector(size), self._make_calc(name),
                                         prerequisites_of_calc=tickets)
        self.DeclareVectorOutputPort(
            "running_enabled", BasicVector(1), self._CalcRunningEnabled,
            prerequisites_of_calc=mode_ticket | {self.time_ticket()})
        self.DeclareVectorOutputPort(
            "mode", BasicVector(1), lambda c, o: o.SetFromVector([float(self.mode(c))]),
            prerequisites_of_calc=mode_ticket)

    def mode(self, context) -> int:
        """The stored mode."""
        return round(context.get_discrete_state(self._mode_index).get_value()[0])

    def _make_calc(self, name):
        def calc(context, output):
            chain = MODE_NAMES[self.mode(context)]
            output.SetFromVector(self._inputs[chain, name].Eval(context))
        return calc

    def _CalcRunningEnabled(self, context, output) -> None:
        mode, t = self.mode(context), context.get_time()
        early = mode == WALK_IN and t >= self.launch_time - self.lag - 1e-9
        output.SetFromVector([1.0 if mode == RUN or early else 0.0])

    def _Update(self, context, state) -> EventStatus:
        handover = float(self._handover_port.Eval(context)[0])
        old = self.mode(context)
        new = next_gait_mode(old, context.get_time(), self.launch_time,
                             handover if math.isfinite(handover) else math.nan, self.lag)
        if new == old:
            return EventStatus.DidNothing()
        state.get_mutable_discrete_state(self._mode_index).SetFromVector([float(new)])
        return EventStatus.Succeeded()


def AddGaitModeSwitch(builder, *args, **kwargs) -> GaitModeSwitch:
    """Add a :class:`GaitModeSwitch` named ``gait_mode_switch`` to ``builder``."""
    system = builder.AddSystem(GaitModeSwitch(*args, **kwargs))
    system.set_name("gait_mode_switch")
    return system
