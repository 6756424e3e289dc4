"""Running gait state machine as a Drake system (thesis §6.3).

:class:`RunningGaitStateMachine` keeps the :class:`~loco_drake.running.gait_phase.GaitState`
of a BID running gait in its discrete state and advances it every ``period`` with the pure
rule :func:`~loco_drake.running.gait_phase.running_gait_transition` (flight → stance when the
descending CoM reaches the touch-down height, optionally waiting for the landing sole;
stance → flight after the stance time; ``HOLD`` while switched off, a launch when switched on).
"""

from __future__ import annotations

from pydrake.systems.framework import EventStatus, LeafSystem

from loco_drake.running.gait_phase import INITIAL_GAIT_STATE, GaitState, running_gait_transition
from loco_drake.tools.validation import check_nonnegative, check_positive


class RunningGaitStateMachine(LeafSystem):
    """Flight/stance phases of BID running from the measured CoM state.

    .. pydrake_system::

        name: RunningGaitStateMachine
        input_ports:
        - com_state
        - gait_timing
        - enabled (optional)
        - landing_sole_height (optional)
        output_ports:
        - gait_state

    ``com_state`` is ``[x; ẋ]`` (6) [m, m/s]; ``gait_timing`` (2) is
    ``[z_TD, T_s]``: the absolute touch-down height [m] of the upcoming stance (safeguarded,
    (6.8)) and the stance time [s] of the current or upcoming stance, as published by the BID
    planner; ``enabled`` (1) > 0.5 runs the gait (unconnected: always on);
    ``landing_sole_height`` (1) [m] the landing sole above its floor (unconnected: the
    touch-down follows the CoM alone). Discrete state:
    ``[phase, start_time, touchdowns]`` (see :class:`GaitState`), advanced by
    :func:`running_gait_transition` every ``period`` [s].

    ``gait_state`` (3) is the phase *at the current time*: the stored state with the transition
    rule applied to the current inputs. It therefore has direct feedthrough from both inputs,
    so that a planner sampling at the same tick sees a touch-down in the tick it happens (the
    loop through the plant is not algebraic: the plant's ``state`` output and the planner's
    ``gait_timing`` come from state). The stored state equals this output after each update.
    """

    def __init__(
        self,
        period: float = 1e-3,
        initial_state: GaitState = INITIAL_GAIT_STATE,
        contact_height: float = 0.01,
        late_drop: float = 0.05,
    ) -> None:
        super().__init__()
        check_positive("period", period)
        self._contact_height = check_positive("contact_height", contact_height)
        self._late_drop = check_nonnegative("late_drop", late_drop)
        check_nonnegative("initial_state.touchdowns", initial_state.touchdowns)
        self._com_port = self.DeclareVectorInputPort("com_state", 6)
        self._timing_port = self.DeclareVectorInputPort("gait_timing", 2)
        self._enabled_port = self.DeclareVectorInputPort("enabled", 1)
        self._sole_port = self.DeclareVectorInputPort("landing_sole_height", 1)
        self._state_index = self.DeclareDiscreteState(initial_state.vector())
        self._has = None  # whether enabled and landing_sole_height have values, once per run
        prerequisites = {self.time_ticket(), self.discrete_state_ticket(self._state_index)}
        prerequisites |= {self.input_port_ticket(port.get_index()) for port in (
            self._com_port, self._timing_port, self._enabled_port, self._sole_port)}
        self._output = self.DeclareVectorOutputPort("gait_state", 3, self._CalcGaitState,
                                                    prerequisites_of_calc=prerequisites)
        self.DeclareInitializationUnrestrictedUpdateEvent(self._Initialize)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._Update)

    def stored_state(self, context) -> GaitState:
        """The gait state stored in ``context`` (as of the last update)."""
        return GaitState.from_vector(context.get_discrete_state(self._state_index).get_value())

    def _Initialize(self, context, state) -> EventStatus:
        self._has = None  # check the optional inputs again for this run
        return EventStatus.DidNothing()

    def _current(self, context) -> GaitState:
        if self._has is None:
            self._has = (self._enabled_port.HasValue(context),
                         self._sole_port.HasValue(context))
        has_enabled, has_sole = self._has
        com = self._com_port.Eval(context)
        z_td, stance_time = self._timing_port.Eval(context).tolist()
        enabled = not has_enabled or float(self._enabled_port.Eval(context)[0]) > 0.5
        sole = float(self._sole_port.Eval(context)[0]) if has_sole else None
        return running_gait_transition(
            self.stored_state(context),
            context.get_time(),
            float(com[2]),
            float(com[5]),
            z_td,
            stance_time,
            enabled,
            sole,
            self._contact_height,
            self._late_drop,
        )

    def _CalcGaitState(self, context, output) -> None:
        output.SetFromVector(self._current(context).vector())

    def _Update(self, context, state) -> EventStatus:
        # the output is the rule applied at this tick: evaluated once (a planner updating
        # at the same tick reads the same cache entry)
        new = self._output.Eval(context)
        if (new == context.get_discrete_state(self._state_index).get_value()).all():
            return EventStatus.DidNothing()
        state.get_mutable_discrete_state(self._state_index).SetFromVector(new)
        return EventStatus.Succeeded()


def AddRunningGaitStateMachine(builder, period: float = 1e-3, **kwargs) -> RunningGaitStateMachine:
    """Add a :class:`RunningGaitStateMachine` named ``running_gait`` to ``builder``."""
    system = builder.AddSystem(RunningGaitStateMachine(period, **kwargs))
    system.set_name("running_gait")
    return system
