"""Walk → run → walk: the gait modes and the footholds of the walk after a run.

None of the thesis' simulations switches between its two gaits; this module holds the pure
rules of the switch that :class:`~loco_drake.systems.gait_mode_switch.GaitModeSwitch` and
:class:`~loco_drake.systems.run_to_walk.RunToWalkFootsteps` apply:

* :func:`next_gait_mode` — walking (DCM, ch. 5) until the launch time, a single support of the
  walking plan, which becomes the first BID stance (ch. 6); running until the hand-over, a
  running touch-down chosen by the footstep source; walking again after it.
* :func:`walk_out_footholds` — the walking plan that takes over at a running touch-down. The
  touch-down is the start of a single support on the landed foot (a running stance has no
  double support); the airborne foot swings from where it is to a foothold chosen from the
  measured DCM ``ξ = x + b ẋ`` (5.4): in single support on a stance point ``r`` the DCM
  diverges as ``ξ(t) = r + e^{t/b} (ξ0 - r)`` (5.9), so stepping onto the DCM at the end of
  the swing, ``r + e^{T_ss/b}(ξ0 - r)``, stops the robot (clamped to the step limits; the
  walking planner's step adjustment (5.64)–(5.67) corrects the rest); the landed foot then
  steps beside it and the walk ends in double support.
"""

from __future__ import annotations

import math

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array, check_nonnegative, check_positive

WALK_IN, RUN, WALK_OUT = 0, 1, 2
MODE_NAMES = ("walk_in", "run", "walk_out")


def next_gait_mode(mode: int, time: float, launch_time: float, handover_time: float,
                   lag: float = 0.0) -> int:
    """The gait mode at ``time`` [s].

    Args:
        mode: ``WALK_IN``, ``RUN`` or ``WALK_OUT`` before this step.
        time: current time [s].
        launch_time: start of the first BID stance [s].
        handover_time: running touch-down at which walking takes over [s] (NaN: none yet).
        lag: the walking chain takes over this long after the hand-over [s] (the ticks its
            planners need to see the new footstep plan).

    Returns:
        ``RUN`` from ``launch_time``, ``WALK_OUT`` from ``handover_time + lag``; modes never
        go back.
    """
    if mode not in (WALK_IN, RUN, WALK_OUT):
        raise ConfigError(f"mode={mode!r} must be 0 (walk_in), 1 (run) or 2 (walk_out)")
    if mode == WALK_IN and time >= launch_time:
        mode = RUN
    if mode == RUN and math.isfinite(handover_time) and time >= handover_time + lag:
        mode = WALK_OUT
    return mode


def walk_out_footholds(stance_side: int, stance_foot, swing_foot, dcm, heading: float,
                       step_width: float, time_constant: float, single_support_time: float,
                       max_step: float, max_lateral: float = 0.1):
    """Footholds of the walk that takes over at a running touch-down.

    Args:
        stance_side: +1 if the landed (stance) foot is the left one, -1 the right one.
        stance_foot: measured landed sole [m], (3,).
        swing_foot: measured airborne sole [m], (3,) (where its swing starts).
        dcm: measured DCM ``x + b ẋ`` [m], (≥ 2,).
        heading: walking heading θ [rad].
        step_width: lateral distance of the feet [m].
        time_constant: b = sqrt(Δz_vrp / g) [s].
        single_support_time: T_ss of the first walking step [s].
        max_step: largest forward step [m] (backward steps up to a quarter of it).
        max_lateral: largest lateral DCM correction of the step [m].

    Returns:
        ``(footholds (4, 3) [m], sides)``: the swing foot's start, the stance foot, the
        capture step (5.9) of the swing foot and the stance foot beside it (final double
        support); sides ``"left"``/``"right"``.
    """
    if stance_side not in (1, -1):
        raise ConfigError(f"stance_side={stance_side!r} must be +1 (left) or -1 (right)")
    p1 = as_finite_array("stance_foot", stance_foot, (3,))
    p0 = as_finite_array("swing_foot", swing_foot, (3,))
    xi = as_finite_array("dcm", np.asarray(dcm, dtype=float)[:2], (2,))
    width = check_positive("step_width", step_width)
    b = check_positive("time_constant", time_constant)
    t_ss = check_nonnegative("single_support_time", single_support_time)
    reach = check_positive("max_step", max_step)
    lateral = check_nonnegative("max_lateral", max_lateral)
    c, s = math.cos(heading), math.sin(heading)
    d = math.exp(t_ss / b) * (xi - p1[:2])  # DCM at the end of the swing, from the stance
    along = float(np.clip(c * d[0] + s * d[1], -0.25 * reach, reach))
    across = float(np.clip(-s * d[0] + c * d[1], -lateral, lateral)) - stance_side * width
    # the swing foot must stay on its own side of the stance foot
    across = -stance_side * max(-stance_side * across, 0.5 * width)
    p2 = p1.copy()
    p2[:2] += [c * along - s * across, s * along + c * across]
    p3 = p2.copy()
    p3[:2] += stance_side * width * np.array([-s, c])
    p2[2] = p3[2] = p1[2]
    side = "left" if stance_side > 0 else "right"
    other = "right" if stance_side > 0 else "left"
    return np.array([p0, p1, p2, p3]), (other, side, other, side)
