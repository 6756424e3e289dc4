"""Phases of the running gait and the rule that advances them (thesis §6.3).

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

:func:`running_gait_transition` is the pure rule on a :class:`GaitState`;
:class:`~loco_drake.systems.running_gait.RunningGaitStateMachine` applies it every tick.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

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
        """``[phase, start_time, touchdowns]`` as a vector (a system's output)."""
        return np.array([float(self.phase), self.start_time, float(self.touchdowns)])

    @staticmethod
    def from_vector(value) -> GaitState:
        """Inverse of :meth:`vector`."""
        phase, start_time, touchdowns = (value.tolist() if hasattr(value, "tolist")
                                         else value)
        return GaitState(round(phase), float(start_time), round(touchdowns))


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
