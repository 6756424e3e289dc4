"""Running gait state machine: flight and stance phases from the CoM state (thesis §6.3).

The phase of a BID running gait is not scheduled by a footstep plan but follows from the CoM:

* flight → stance (touch-down) when the CoM is at or below the touch-down height
  ``z_TD = z_floor + Δz_TD`` of the upcoming stance and descending, ``z ≤ z_TD`` and ``ż < 0``
  (the instant (6.6) predicts);
* stance → flight (take-off) when the stance time ``T_s`` since touch-down is over.

Optionally the touch-down also waits for the landing sole (whole-body feet track their swing
references with a lag, so the CoM can reach ``z_TD`` before the foot is down): flight → stance
then needs the sole within ``contact_height`` of the floor, or the CoM ``late_drop`` below
``z_TD`` (a foot that does not arrive).

A gait that is switched off (``HOLD``, e.g. while another controller walks) starts with a
*launch*: a stance from the current state (the walking single support becomes the first BID
stance) when it is switched on; switching it off returns it to ``HOLD``.

:func:`running_gait_transition` is the pure rule; :class:`RunningGaitStateMachine` keeps the
:class:`GaitState` in its discrete state and applies the rule every ``period``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.systems.framework import EventStatus, LeafSystem

from loco_drake.tools.validation import check_nonnegative, check_positive

HOLD = -1  # not running (switched off)
FLIGHT = 0
STANCE = 1
_TIME_TOLERANCE = 1e-9  # [s] a stance of T_s ends at the tick that reaches T_s


class GaitState(NamedTuple):
    """Phase of the running gait.

    Attributes:
        phase: ``FLIGHT`` (0), ``STANCE`` (1) or ``HOLD`` (-1, not running).
        start_time: time [s] at which the current phase began (take-off or touch-down).
        touchdowns: number of touch-downs so far; the current stance has index
            ``touchdowns - 1``, the upcoming one (in flight) index ``touchdowns``.
    """

    phase: int
    start_time: float
    touchdowns: int

    @property
    def stance_index(self) -> int:
        """Index of the current (stance) or upcoming (flight) stance."""
        return self.touchdowns - 1 if self.phase == STANCE else self.touchdowns

    def vector(self) -> np.ndarray:
        """``[phase, start_time, touchdowns]`` as the system's output vector."""
        return np.array([float(self.phase), self.start_time, float(self.touchdowns)])

    @staticmethod
    def from_vector(value) -> GaitState:
        """Inverse of :meth:`vector`."""
        return GaitState(round(value[0]), float(value[1]), round(value[2]))


#: Default start: in flight since t = 0, no touch-down yet.
INITIAL_GAIT_STATE = GaitState(FLIGHT, 0.0, 0)


def running_gait_transition(
    state: GaitState,
    time: float,
    com_height: float,
    com_vertical_velocity: float,
    touchdown_com_height: float,
    stance_time: float,
    enabled: bool = True,
    landing_sole_height: float | None = None,
    contact_height: float = 0.01,
    late_drop: float = 0.05,
) -> GaitState:
    """One step of the running gait state machine.

    Args:
        state: the phase before this step.
        time: current time [s].
        com_height: CoM height z [m].
        com_vertical_velocity: ż [m/s].
        touchdown_com_height: absolute touch-down height z_TD of the upcoming stance [m].
        stance_time: T_s of the current stance [s].
        enabled: False switches the gait off (``HOLD``, touch-downs kept).
        landing_sole_height: height of the landing sole above its floor [m]; None: the
            touch-down follows the CoM alone (the thesis' rule).
        contact_height: the landing sole is down within this height [m].
        late_drop: without the sole down, the touch-down happens this far below z_TD [m].

    Returns:
        The phase at ``time``: touch-down when ``z ≤ z_TD`` and ``ż < 0`` in flight, take-off
        when ``time - start_time ≥ T_s`` in stance; a launch (a stance beginning at ``time``)
        when a held gait is enabled; ``HOLD`` when disabled; otherwise ``state`` unchanged.
    """
    if not enabled:
        return state if state.phase == HOLD else GaitState(HOLD, time, state.touchdowns)
    if state.phase == HOLD:
        return GaitState(STANCE, time, state.touchdowns + 1)
    if state.phase == FLIGHT:
        sole_down = (landing_sole_height is None or landing_sole_height <= contact_height
                     or com_height <= touchdown_com_height - late_drop)
        if com_height <= touchdown_com_height and com_vertical_velocity < 0.0 and sole_down:
            return GaitState(STANCE, time, state.touchdowns + 1)
        return state
    if time - state.start_time >= stance_time - _TIME_TOLERANCE:
        return GaitState(FLIGHT, time, state.touchdowns)
    return state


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
        self.DeclareVectorOutputPort("gait_state", 3, self._CalcGaitState)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._Update)

    def stored_state(self, context) -> GaitState:
        """The gait state stored in ``context`` (as of the last update)."""
        return GaitState.from_vector(context.get_discrete_state(self._state_index).get_value())

    def _current(self, context) -> GaitState:
        com = self._com_port.Eval(context)
        z_td, stance_time = self._timing_port.Eval(context)
        enabled = (not self._enabled_port.HasValue(context)
                   or float(self._enabled_port.Eval(context)[0]) > 0.5)
        sole = (float(self._sole_port.Eval(context)[0]) if self._sole_port.HasValue(context)
                else None)
        return running_gait_transition(
            self.stored_state(context),
            context.get_time(),
            float(com[2]),
            float(com[5]),
            float(z_td),
            float(stance_time),
            enabled,
            sole,
            self._contact_height,
            self._late_drop,
        )

    def _CalcGaitState(self, context, output) -> None:
        output.SetFromVector(self._current(context).vector())

    def _Update(self, context, state) -> EventStatus:
        new = self._current(context)
        if new == self.stored_state(context):
            return EventStatus.DidNothing()
        state.get_mutable_discrete_state(self._state_index).SetFromVector(new.vector())
        return EventStatus.Succeeded()


def AddRunningGaitStateMachine(builder, period: float = 1e-3, **kwargs) -> RunningGaitStateMachine:
    """Add a :class:`RunningGaitStateMachine` named ``running_gait`` to ``builder``."""
    system = builder.AddSystem(RunningGaitStateMachine(period, **kwargs))
    system.set_name("running_gait")
    return system
