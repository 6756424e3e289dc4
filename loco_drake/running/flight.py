"""Ballistic flight and touch-down prediction for BID running (thesis §6.3).

During flight the CoM follows its natural dynamics (6.3–6.4); the touch-down happens when the
descending CoM reaches ``z_TD = z_floor + Δz_TD``. The relative touch-down height is lowered
by the safeguard (6.8) whenever the ballistic apex would not clear it by at least
``min_apex_above_touchdown``, which keeps the square root in (6.6) real.

All functions are vectorised over leading axes; units are SI (m, m/s, s).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import sqrt

import numpy as np

GRAVITY = 9.81
"""Magnitude of the gravitational acceleration g [m/s²]; gravity vector is [0, 0, -g]."""


def ballistic_state(
    position: np.ndarray, velocity: np.ndarray, duration: float | np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """CoM state after ``duration`` [s] of flight, (6.3)–(6.4).

    Args:
        position: CoM position [m], shape (..., 3).
        velocity: CoM velocity [m/s], shape (..., 3).
        duration: flight duration [s], scalar or shape (...).

    Returns:
        (position, velocity) after the flight, each shape (..., 3).
    """
    dt = np.asarray(duration, dtype=float)[..., None]
    g_vec = np.array([0.0, 0.0, -GRAVITY])
    return position + velocity * dt + 0.5 * g_vec * dt**2, velocity + g_vec * dt


def time_to_apex(vertical_velocity: float | np.ndarray) -> float | np.ndarray:
    """Time until the apex ż = 0 of the ballistic curve, Δt_apex = ż/g [s], (6.5)."""
    return vertical_velocity / GRAVITY


def safeguarded_touchdown_height(
    com_height: float | np.ndarray,
    vertical_velocity: float | np.ndarray,
    floor_height: float | np.ndarray,
    touchdown_height: float | np.ndarray,
    min_apex_above_touchdown: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Relative touch-down height with the safeguard (6.8).

    ``Δz_TD = min(Δz_TD,des, z - z_floor + ż²/(2g) - Δz_apex,TD,min)``: the ballistic apex
    height ``z + ż²/(2g)`` then always exceeds ``z_TD`` by at least the margin, so the
    touch-down time (6.6) is real.

    Args:
        com_height: current CoM height z [m].
        vertical_velocity: current vertical CoM velocity ż [m/s].
        floor_height: floor height of the upcoming stance z_floor [m].
        touchdown_height: desired relative touch-down height Δz_TD,des [m].
        min_apex_above_touchdown: Δz_apex,TD,min [m], > 0.

    Returns:
        (Δz_TD [m], active) where ``active`` is True where the safeguard lowered the height.
    """
    energy_height = com_height + np.square(vertical_velocity) / (2.0 * GRAVITY)
    limit = energy_height - floor_height - min_apex_above_touchdown
    active = np.asarray(limit < touchdown_height)
    return np.minimum(touchdown_height, limit), active


def time_to_touchdown(
    com_height: float | np.ndarray,
    vertical_velocity: float | np.ndarray,
    touchdown_com_height: float | np.ndarray,
) -> np.ndarray:
    """Remaining flight time until the descending CoM reaches z_TD [s], (6.6).

    ``Δt_TD = ż/g + sqrt(2 (z - z_TD)/g + (ż/g)²)``, clipped at 0 (a CoM already below
    z_TD and descending touches down now). The caller guarantees a real root, e.g. with
    :func:`safeguarded_touchdown_height`.
    """
    rate = vertical_velocity / GRAVITY
    radicand = 2.0 * (com_height - touchdown_com_height) / GRAVITY + rate * rate
    return np.maximum(rate + np.sqrt(np.maximum(radicand, 0.0)), 0.0)


@dataclass(frozen=True)
class TouchdownPrediction:
    """Previewed touch-down of the current flight, (6.7).

    Attributes:
        position: CoM position at touch-down [m], shape (3,).
        velocity: CoM velocity at touch-down [m/s], shape (3,).
        time_to_touchdown: remaining flight time [s].
        touchdown_height: relative touch-down height Δz_TD actually used [m].
        safeguard_active: True if (6.8) lowered Δz_TD below the desired value.
    """

    position: np.ndarray
    velocity: np.ndarray
    time_to_touchdown: float
    touchdown_height: float
    safeguard_active: bool


def predict_touchdown(
    position: np.ndarray,
    velocity: np.ndarray,
    floor_height: float,
    touchdown_height: float,
    min_apex_above_touchdown: float,
) -> TouchdownPrediction:
    """Touch-down state of the current flight (6.6)–(6.8).

    Args:
        position: current CoM position [m], shape (3,).
        velocity: current CoM velocity [m/s], shape (3,).
        floor_height: floor height of the upcoming stance [m].
        touchdown_height: desired relative touch-down height Δz_TD,des [m].
        min_apex_above_touchdown: safeguard margin Δz_apex,TD,min [m].
    """
    pos, vel, dt, dz_td, active = touchdown_floats(
        position.tolist(),
        velocity.tolist(),
        floor_height,
        touchdown_height,
        min_apex_above_touchdown,
    )
    return TouchdownPrediction(np.array(pos), np.array(vel), dt, dz_td, active)


def touchdown_floats(
    position: list,
    velocity: list,
    floor_height: float,
    touchdown_height: float,
    margin: float,
    perturbation_acceleration: tuple = (0.0, 0.0, 0.0),
) -> tuple[list, list, float, float, bool]:
    """Scalar form of :func:`predict_touchdown` on Python floats (for the per-tick planner).

    With a known constant perturbation acceleration ``e = F_p/m`` [m/s²] the flight is
    ballistic in the tilted field ``g_vec + e``: (6.6)–(6.8) hold with ``g' = g - e_z`` in
    place of g, and the horizontal motion gains ``e_xy Δt²/2`` (the extension of
    (6.3)–(6.4) used by :func:`~loco_drake.running.preview.preview_stances`).

    Returns:
        (position, velocity, time_to_touchdown, touchdown_height, safeguard_active).
    """
    x, y, z = position
    vx, vy, vz = velocity
    ex, ey, ez = perturbation_acceleration
    g = GRAVITY - ez
    limit = z + vz * vz / (2.0 * g) - floor_height - margin  # (6.8)
    dz_td = min(touchdown_height, limit)
    rate = vz / g
    radicand = 2.0 * (z - floor_height - dz_td) / g + rate * rate
    dt = max(rate + sqrt(max(radicand, 0.0)), 0.0)  # (6.6)
    h = 0.5 * dt * dt
    pos = [x + vx * dt + ex * h, y + vy * dt + ey * h, z + vz * dt - 0.5 * g * dt * dt]  # (6.7)
    vel = [vx + ex * dt, vy + ey * dt, vz - g * dt]
    return pos, vel, dt, dz_td, limit < touchdown_height
