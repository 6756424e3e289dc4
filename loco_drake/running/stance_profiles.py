"""Polynomial CoM stance profiles of BID running (thesis §6.1, §6.4.1–6.4.2).

During stance ``i`` (time ``t ∈ [0, T_s]`` since touch-down) each CoM coordinate is a
polynomial ``σ(t) = t(t)ᵀ p`` (6.2) with ascending coefficients ``p``; arrays here always hold
6 coefficients ``[p0 … p5]`` (z uses 5, its ``p5`` is 0).

Vertical (6.9)–(6.17), z of 4th order: ``z(0) = z_TD``, ``ż(0) = ż_TD``, ``z̈(0) = z̈(T_s) = -g``
(no leg force at touch-down and take-off) leave ``z(t) = z_TD + ż_TD t - g t²/2 + a (t⁴ - 2 T_s t³)``
with one free parameter ``a``; the apex after take-off ``z_TO + ż_TO²/(2g) = z_apex`` fixes it.
Writing ``u = ż_TO``: ``z_TO = z_TD + (ż_TD + u) T_s/2``, so ``u² + g T_s u +
2g (z_TD + ż_TD T_s/2 - z_apex) = 0`` and the upward root is taken. The vertical leg force is
``m (z̈ + g) = 12 m a t (t - T_s)``, so ``a < 0`` means the leg pushes.

Horizontal (6.18)–(6.20), x and y of 5th order: ``x(0) = x_TD``, ``ẋ(0) = ẋ_TD``,
``ẍ(0) = ẍ(T_s) = 0`` leave ``x(t) = x_TD + ẋ_TD t + p4 φ4(t) + p5 φ5(t)`` with
``φ4 = t⁴ - 2 T_s t³`` and ``φ5 = t⁵ - (10/3) T_s² t³``; the fifth condition
``x(T_s) + T_f ẋ(T_s) = x_TD,i+1`` (6.19) is the line ``c4 p4 + c5 p5 = R`` and the remaining
parameter along that line is used for force focusing (:mod:`loco_drake.running.focusing`).
"""

from __future__ import annotations

import numpy as np

from loco_drake.errors import InfeasibleError
from loco_drake.running.flight import GRAVITY

_POWERS = np.arange(6)


def time_row(t: float | np.ndarray, derivative: int = 0) -> np.ndarray:
    """Time-mapping row ``t^(d)(t)ᵀ`` of (6.2) for 6 coefficients, shape (..., 6).

    ``derivative`` 0, 1, 2 gives the rows of position, velocity and acceleration.
    """
    if isinstance(t, (float, int)) or np.ndim(t) == 0:
        return np.array(_scalar_row(float(t), derivative))
    t = np.asarray(t, dtype=float)[..., None]
    k = _POWERS
    if derivative == 0:
        return t**k
    if derivative == 1:
        return np.where(k >= 1, k * t ** np.maximum(k - 1, 0), 0.0)
    if derivative == 2:
        return np.where(k >= 2, k * (k - 1) * t ** np.maximum(k - 2, 0), 0.0)
    raise ValueError(f"derivative={derivative!r} must be 0, 1 or 2")


def _scalar_row(t: float, derivative: int) -> list[float]:
    t2 = t * t
    t3 = t2 * t
    if derivative == 0:
        return [1.0, t, t2, t3, t3 * t, t3 * t2]
    if derivative == 1:
        return [0.0, 1.0, 2.0 * t, 3.0 * t2, 4.0 * t3, 5.0 * t3 * t]
    if derivative == 2:
        return [0.0, 0.0, 2.0, 6.0 * t, 12.0 * t2, 20.0 * t3]
    raise ValueError(f"derivative={derivative!r} must be 0, 1 or 2")


def vertical_takeoff_velocity(
    z_td: np.ndarray, zd_td: np.ndarray, stance_time: np.ndarray, apex_height: np.ndarray
) -> np.ndarray:
    """Upward take-off velocity ż_TO [m/s] that meets the apex height, root of (6.16)–(6.17).

    Args:
        z_td, zd_td: vertical touch-down position [m] and velocity [m/s].
        stance_time: T_s [s].
        apex_height: absolute apex height after take-off z_apex [m], (6.15).

    Raises:
        InfeasibleError: if no upward take-off reaches the apex (e.g. a step up that is too
            high for the given apex and touch-down heights).
    """
    gt = GRAVITY * stance_time
    offset = z_td + 0.5 * zd_td * stance_time - apex_height
    disc = gt * gt - 8.0 * GRAVITY * offset
    u = 0.5 * (-gt + np.sqrt(np.maximum(disc, 0.0)))
    if np.any(offset >= 0.0):
        bad = np.flatnonzero(np.atleast_1d(offset >= 0.0))
        raise InfeasibleError(
            f"apex_height={np.atleast_1d(apex_height)[bad]} [m] is not reachable with an "
            f"upward take-off from touch-down height z_TD={np.atleast_1d(z_td)[bad]} [m] "
            f"(stance index {bad.tolist()})"
        )
    return u


def vertical_free_parameter(
    zd_td: np.ndarray, stance_time: np.ndarray, takeoff_velocity: np.ndarray
) -> np.ndarray:
    """Free vertical parameter ``a = p4`` from the take-off velocity, (6.10)/(6.17).

    From ``ż_TO = ż_TD - g T_s - 2 a T_s³``.
    """
    return (zd_td - GRAVITY * stance_time - takeoff_velocity) / (2.0 * stance_time**3)


def vertical_coefficients(
    z_td: np.ndarray, zd_td: np.ndarray, stance_time: np.ndarray, a: np.ndarray
) -> np.ndarray:
    """Vertical stance polynomial (6.22), shape (..., 6) with ``p5 = 0``.

    ``p = [z_TD, ż_TD, -g/2, -2 a T_s, a, 0]`` satisfies the four rows of (6.9).
    """
    z_td, zd_td, stance_time, a = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (z_td, zd_td, stance_time, a))
    )
    zeros = np.zeros_like(z_td)
    return np.stack(
        [z_td, zd_td, np.full_like(z_td, -0.5 * GRAVITY), -2.0 * a * stance_time, a, zeros],
        axis=-1,
    )


def horizontal_constraint_row(
    stance_time: np.ndarray, flight_time: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients ``(c4, c5)`` of the fifth horizontal condition in (p4, p5), (6.18)–(6.19).

    ``x(T_s) + T_f ẋ(T_s) = x_TD + ẋ_TD (T_s + T_f) + c4 p4 + c5 p5`` with
    ``c4 = φ4(T_s) + T_f φ4'(T_s) = -T_s⁴ - 2 T_s³ T_f`` and
    ``c5 = φ5(T_s) + T_f φ5'(T_s) = -(7/3) T_s⁵ - 5 T_s⁴ T_f``.
    """
    t3 = stance_time**3
    t4 = t3 * stance_time
    return -t4 - 2.0 * t3 * flight_time, -(7.0 / 3.0) * t4 * stance_time - 5.0 * t4 * flight_time


def horizontal_coefficients(
    x_td: np.ndarray, xd_td: np.ndarray, p4: np.ndarray, p5: np.ndarray, stance_time: np.ndarray
) -> np.ndarray:
    """Horizontal stance polynomial (6.23), shape (..., 6).

    ``p = [x_TD, ẋ_TD, 0, -2 T_s p4 - (10/3) T_s² p5, p4, p5]`` satisfies the first four rows of
    (6.18) for any ``(p4, p5)``.
    """
    x_td, xd_td, p4, p5, stance_time = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (x_td, xd_td, p4, p5, stance_time))
    )
    p3 = -2.0 * stance_time * p4 - (10.0 / 3.0) * stance_time**2 * p5
    return np.stack([x_td, xd_td, np.zeros_like(x_td), p3, p4, p5], axis=-1)


def horizontal_family(
    x_td: float, xd_td: float, next_td: float, stance_time: float, flight_time: float
) -> tuple[np.ndarray, np.ndarray]:
    """All horizontal profiles meeting the five conditions (6.18), as in (6.20).

    Returns:
        (p_particular, r): shape (6,) each; every ``p_particular + β r`` satisfies (6.18) and
        ``r`` spans the one-dimensional null space (the focusing direction).
    """
    c4, c5 = horizontal_constraint_row(stance_time, flight_time)
    rest = next_td - x_td - xd_td * (stance_time + flight_time)
    cc = c4 * c4 + c5 * c5
    particular = horizontal_coefficients(x_td, xd_td, c4 * rest / cc, c5 * rest / cc, stance_time)
    scale = np.sqrt(cc)
    null = horizontal_coefficients(0.0, 0.0, -c5 / scale, c4 / scale, stance_time)
    return particular, null


def evaluate(coefficients: np.ndarray, t: float | np.ndarray, derivative: int = 0) -> np.ndarray:
    """Evaluate stance polynomials ``t^(d)(t)ᵀ p`` (6.2).

    Args:
        coefficients: shape (..., 6) ascending coefficients.
        t: time in stance [s], scalar or shape (M,).
        derivative: 0, 1 or 2.

    Returns:
        shape (...,) for scalar ``t``, else (..., M).
    """
    rows = time_row(t, derivative)
    if rows.ndim == 1:
        return coefficients @ rows
    return coefficients @ rows.T


def stance_feedback_takeoff(
    position: np.ndarray,
    velocity: np.ndarray,
    coefficients: np.ndarray,
    stance_time: float,
    time_in_stance: float,
    propagate_velocity_error: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """Predicted take-off state from the measured state during stance, (6.43).

    ``[σ_TO; σ̇_TO] = [σ; σ̇] + [t(T_s) - t(t_s); ṫ(T_s) - ṫ(t_s)]ᵀ p`` for σ ∈ {x, y, z}: the
    measured state plus what the (frozen) profile still adds until take-off. The printed form
    adds the *planned* position increment, which already contains the planned velocity; with
    ``propagate_velocity_error`` the velocity error ``σ̇ - σ̇_plan(t_s)`` is also carried over the
    remaining stance time, ``+ (σ̇ - ṫ(t_s)ᵀ p)(T_s - t_s)``, which is exact for a point mass
    driven by the frozen force profile.

    Args:
        position, velocity: measured CoM state [m], [m/s], shape (3,).
        coefficients: frozen stance polynomials, shape (3, 6).
        stance_time: T_s [s]; time_in_stance: t_s [s].
        propagate_velocity_error: use the exact point-mass form described above.
    """
    now1 = time_row(time_in_stance, 1)
    d0 = time_row(stance_time, 0) - time_row(time_in_stance, 0)
    d1 = time_row(stance_time, 1) - now1
    to_position = position + coefficients @ d0
    if propagate_velocity_error:
        to_position = to_position + (velocity - coefficients @ now1) * (
            stance_time - time_in_stance
        )
    return to_position, velocity + coefficients @ d1
