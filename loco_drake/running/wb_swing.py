"""Receding swing-foot references for whole-body BID running (thesis §6.8.2 with (4.14)–(4.16)).

In running both next aim points move every tick (in flight the first foothold is the BID
control input, in stance the second), and so do the predicted touch-down instants. A swing
polynomial fixed at lift-off cannot follow them; instead every tick starts a quintic
(position, velocity and acceleration at both ends) from the current reference state and
advances it by one period, so the reference stays C² while its goal moves:

* x, y: to the aim point at the predicted touch-down, with zero velocity and acceleration;
* z: before mid-swing to the apex ``floor + clearance`` at mid-swing (zero rates there),
  after it to ``floor - penetration`` at touch-down (zero rates).

The goal is frozen during the last ``freeze_time`` before touch-down (a late correction would
ask for very large accelerations); the executed foothold is then the measured one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from loco_drake.tools.validation import check_nonnegative, check_positive


def _quintic_state(p0, v0, a0, p1, v1, T: float, t: float):
    """``(p, v, a)`` at ``t < T`` on the quintic from ``(p0, v0, a0)`` to ``(p1, v1, 0)``
    in ``T`` [s]: plain arithmetic, so floats and numpy arrays alike (see
    :func:`quintic_step` for the coefficients)."""
    TT = T * T
    h = p1 - p0 - v0 * T - 0.5 * a0 * TT
    dv = v1 - v0 - a0 * T
    da = -a0
    c3 = (20.0 * h - 8.0 * dv * T + da * TT) / (2.0 * TT * T)
    c4 = (-30.0 * h + 14.0 * dv * T - 2.0 * da * TT) / (2.0 * TT * TT)
    c5 = (12.0 * h - 6.0 * dv * T + da * TT) / (2.0 * TT * TT * T)
    t2 = t * t
    t3 = t2 * t
    p = p0 + v0 * t + 0.5 * a0 * t2 + c3 * t3 + c4 * t3 * t + c5 * t3 * t2
    v = v0 + a0 * t + 3.0 * c3 * t2 + 4.0 * c4 * t3 + 5.0 * c5 * t3 * t
    a = a0 + 6.0 * c3 * t + 12.0 * c4 * t2 + 20.0 * c5 * t3
    return p, v, a


def quintic_step(p0, v0, a0, p1, v1, duration: float, dt: float):
    """State after ``dt`` [s] on the quintic from ``(p0, v0, a0)`` to ``(p1, v1, 0)`` in
    ``duration`` [s] (arrays of any common shape); at or beyond the end, the goal state.

    With ``h = p1 - p0 - v0 T - a0 T²/2``, ``Δv = v1 - v0 - a0 T``, ``Δa = -a0`` the
    coefficients of ``t³, t⁴, t⁵`` are ``(20h - 8ΔvT + ΔaT²)/(2T³)``,
    ``(-30h + 14ΔvT - 2ΔaT²)/(2T⁴)``, ``(12h - 6ΔvT + ΔaT²)/(2T⁵)``.

    Returns:
        ``(p, v, a)`` at ``dt``.
    """
    p0, v0, a0, p1, v1 = (np.asarray(x, dtype=float) for x in (p0, v0, a0, p1, v1))
    T = float(duration)
    if T <= dt or T <= 1e-9:
        return p1.copy(), v1.copy(), np.zeros_like(p1)
    return _quintic_state(p0, v0, a0, p1, v1, T, float(dt))


def quintic_step_scalar(p0: float, v0: float, a0: float, p1: float, v1: float,
                        duration: float, dt: float) -> tuple[float, float, float]:
    """:func:`quintic_step` of one coordinate in plain floats (a swing tick calls it once
    per axis and foot: no small-array overhead)."""
    T = float(duration)
    if T <= dt or T <= 1e-9:
        return float(p1), float(v1), 0.0
    return _quintic_state(float(p0), float(v0), float(a0), float(p1), float(v1), T,
                          float(dt))


@dataclass(frozen=True)
class RunningSwingParams:
    """Swing-foot shaping of whole-body running.

    Attributes:
        clearance: sole height above the floor at mid-swing [m].
        penetration: the sole aims this far below the floor at touch-down [m] (a firm
            contact even with small tracking errors).
        freeze_time: the goal stops moving this long before touch-down [s].
        min_duration: shortest remaining time a quintic is solved for [s].
        arrival_lead: the reference reaches the aim this long before the predicted
            touch-down [s], so that a sole tracking it with a lag is down when the CoM
            reaches the touch-down height (0: at the touch-down).
        touchdown_speed: [m/s] the sole's reference reaches the floor descending at this
            speed (0: at rest), at that speed over the last ``min_duration`` before it, and
            keeps that downward velocity once there: a sole that lags its reference is
            still driven down instead of settling above the floor.
    """

    clearance: float = 0.12
    penetration: float = 0.005
    freeze_time: float = 0.03
    min_duration: float = 0.004
    arrival_lead: float = 0.0
    touchdown_speed: float = 0.0

    def __post_init__(self) -> None:
        check_positive("clearance", self.clearance)
        check_nonnegative("penetration", self.penetration)
        check_nonnegative("freeze_time", self.freeze_time)
        check_positive("min_duration", self.min_duration)
        check_nonnegative("arrival_lead", self.arrival_lead)
        check_nonnegative("touchdown_speed", self.touchdown_speed)


@dataclass(frozen=True)
class FootSwingState:
    """Reference state of one sole frame between ticks (world frame).

    Attributes:
        position, velocity, acceleration: [m, m/s, m/s²], (3,) each.
        lift_time: take-off of the stance this foot left [s].
        goal: the last goal [m], (3,) (kept during the freeze).
    """

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    lift_time: float
    goal: np.ndarray

    @staticmethod
    def at_rest(position, time: float = 0.0) -> FootSwingState:
        """A foot standing (or hanging) still at ``position`` [m]."""
        p = np.array(position, dtype=float)
        return FootSwingState(p, np.zeros(3), np.zeros(3), float(time), p.copy())


def swing_step(
    state: FootSwingState,
    time: float,
    dt: float,
    aim,
    touchdown_time: float,
    floor_height: float,
    params: RunningSwingParams,
) -> FootSwingState:
    """Advance a swing reference from ``time`` to ``time + dt`` [s] towards ``aim`` [m].

    Args:
        state: the reference at ``time``.
        time: current time [s].
        dt: control period [s].
        aim: horizontal aim point (its z is ignored) [m], (≥ 2,).
        touchdown_time: predicted absolute touch-down time of this foot [s].
        floor_height: floor height at the aim point [m].
        params: shaping parameters.

    Returns:
        The reference at ``time + dt``.
    """
    touchdown_time = touchdown_time - params.arrival_lead
    remaining = touchdown_time - time
    if remaining > params.freeze_time:
        goal = np.array([aim[0], aim[1], floor_height - params.penetration], dtype=float)
    else:
        goal = state.goal
    T = max(remaining, params.min_duration)
    p, v, a = state.position.tolist(), state.velocity.tolist(), state.acceleration.tolist()
    g = goal.tolist()
    x = quintic_step_scalar(p[0], v[0], a[0], g[0], 0.0, T, dt)
    y = quintic_step_scalar(p[1], v[1], a[1], g[1], 0.0, T, dt)
    t_mid = 0.5 * (state.lift_time + touchdown_time)
    if time < t_mid:
        apex = floor_height + params.clearance
        z = quintic_step_scalar(p[2], v[2], a[2], apex, 0.0, max(t_mid - time, dt), dt)
    elif params.touchdown_speed > 0.0 and remaining <= params.min_duration:
        # the horizon has collapsed: descend at the touch-down speed until the floor target
        z = (p[2] - params.touchdown_speed * dt, -params.touchdown_speed, 0.0)
    else:
        z = quintic_step_scalar(p[2], v[2], a[2], g[2], -params.touchdown_speed, T, dt)
    if z[0] < g[2]:  # a shrinking horizon must not drive the sole into the floor
        z = (g[2], -params.touchdown_speed, 0.0)
    return FootSwingState(
        np.array([x[0], y[0], z[0]]),
        np.array([x[1], y[1], z[1]]),
        np.array([x[2], y[2], z[2]]),
        state.lift_time,
        goal,
    )
