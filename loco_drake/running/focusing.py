"""Exact force focusing of the horizontal stance profiles (thesis (6.21)–(6.36)).

The leg force line meets the floor at (6.21)
``x_int(t) = x(t) - ẍ(t) / (z̈(t) + g) · (z(t) - z_floor)``.
With the boundary conditions of :mod:`loco_drake.running.stance_profiles`,
``z̈ + g = 12 a t (t - T_s)`` and ``ẍ = 12 p4 t (t - T_s) + 20 p5 t (t - T_s)(t + T_s)``, so the
ratio is ``(p4 + (5/3) p5 (t + T_s)) / a`` and, with ``w(t) = (z(t) - z_floor)/a``,

``x_int(t) = x_TD + ẋ_TD t + p4 ψ4(t) + p5 ψ5(t)``,
``ψ4 = φ4 - w`` (a quadratic) and ``ψ5 = φ5 - (5/3)(t + T_s) w`` (a quintic).

``x_int`` is linear in ``q = [ẋ_TD, p4, p5]`` (plus ``x_TD``), so its mean over the stance
(the foot position, (6.27)) is ``x_TD + mᵀ q`` and its mean-square deviation from that mean
(6.31) is the quadratic form ``qᵀ G q`` with the centred Gram matrix ``G`` of the basis
``[t, ψ4, ψ5]`` over ``[0, T_s]``; both are exact polynomial integrals. Minimising ``qᵀ G q``
along the line ``c4 p4 + c5 p5 = R`` left by (6.18) is a 1-D quadratic (6.35).
"""

from __future__ import annotations

import numpy as np

from loco_drake.running.flight import GRAVITY
from loco_drake.running.stance_profiles import horizontal_constraint_row

_I = np.arange(6)
_HANKEL_INDEX = _I[:, None] + _I[None, :]
_HANKEL_DENOM = 1.0 / (_HANKEL_INDEX + 1.0)
_MEAN_DENOM = 1.0 / (_I + 1.0)


def intersection_basis(
    z_coefficients: np.ndarray, stance_time: np.ndarray, floor_height: np.ndarray
) -> np.ndarray:
    """Coefficients of the basis ``[t, ψ4(t), ψ5(t)]`` of ``x_int - x_TD``, shape (..., 3, 6).

    Args:
        z_coefficients: vertical stance polynomials (..., 6) satisfying (6.9).
        stance_time: T_s [s], shape (...).
        floor_height: floor height of the stance [m], shape (...).
    """
    a = z_coefficients[..., 4]
    w0 = (z_coefficients[..., 0] - floor_height) / a
    w1 = z_coefficients[..., 1] / a
    w2 = -0.5 * GRAVITY / a
    T = np.asarray(stance_time, dtype=float)
    zero = np.zeros_like(w0)
    k = 5.0 / 3.0
    row_t = np.stack([zero, zero + 1.0, zero, zero, zero, zero], axis=-1)
    row4 = np.stack([-w0, -w1, -w2, zero, zero, zero], axis=-1)
    row5 = np.stack(
        [-k * T * w0, -k * (w0 + T * w1), -k * (w1 + T * w2), -k * w2, k * T + zero, zero - 2 / 3],
        axis=-1,
    )
    return np.stack([row_t, row4, row5], axis=-2)


def intersection_moments(
    basis: np.ndarray, stance_time: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Exact mean vector ``m`` (6.27)–(6.28) and centred Gram ``G`` (6.31)–(6.34) of a basis.

    ``m_j = (1/T_s) ∫ b_j dt``, ``G_jk = (1/T_s) ∫ b_j b_k dt - m_j m_k`` over ``[0, T_s]``.

    Args:
        basis: polynomial coefficients, shape (..., K, 6).
        stance_time: T_s [s], shape (...).

    Returns:
        (m, G) of shapes (..., K) and (..., K, K).
    """
    T = np.asarray(stance_time, dtype=float)[..., None]
    powers = T ** np.arange(11)
    hankel = powers[..., _HANKEL_INDEX] * _HANKEL_DENOM
    h = powers[..., :6] * _MEAN_DENOM
    mean = basis @ h[..., None]
    gram = basis @ hankel @ np.swapaxes(basis, -1, -2) - mean @ np.swapaxes(mean, -1, -2)
    return mean[..., 0], gram


def focused_gains(
    stance_time: np.ndarray, flight_time: np.ndarray, gram: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Best-focused ``(p4, p5)`` as linear functions of ``ẋ_TD`` and ``R``, (6.35)–(6.36).

    ``R = x_TD,i+1 - x_TD - ẋ_TD (T_s + T_f)`` is what the fifth condition (6.18) leaves for
    ``c4 p4 + c5 p5``. Along that line ``(p4, p5) = c R/|c|² + β n`` with ``n = (-c5, c4)``;
    the mean-square deviation ``qᵀ G q`` is minimal at
    ``β* = -ñᵀ G q_part / (ñᵀ G ñ)``, ``ñ = [0, n]``, ``q_part = [ẋ_TD, c R/|c|²]``.

    Returns:
        (gain_velocity, gain_rest), each shape (..., 2), such that
        ``[p4, p5] = gain_velocity ẋ_TD + gain_rest R``.
    """
    c4, c5 = horizontal_constraint_row(stance_time, flight_time)
    cc = c4 * c4 + c5 * c5
    g_n0 = -gram[..., 0, 1] * c5 + gram[..., 0, 2] * c4
    g_n1 = -gram[..., 1, 1] * c5 + gram[..., 1, 2] * c4
    g_n2 = -gram[..., 2, 1] * c5 + gram[..., 2, 2] * c4
    den = -c5 * g_n1 + c4 * g_n2
    beta_v = -g_n0 / den
    beta_r = -(g_n1 * c4 + g_n2 * c5) / (cc * den)
    gain_v = np.stack([-c5 * beta_v, c4 * beta_v], axis=-1)
    gain_r = np.stack([c4 / cc - c5 * beta_r, c5 / cc + c4 * beta_r], axis=-1)
    return gain_v, gain_r


def force_line_intersection(
    horizontal_coefficients: np.ndarray,
    z_coefficients: np.ndarray,
    floor_height: float,
    t: np.ndarray,
) -> np.ndarray:
    """Force-line/floor intersection (6.21) evaluated directly at times ``t`` in (0, T_s).

    Args:
        horizontal_coefficients: shape (..., 6) for one or more horizontal axes.
        z_coefficients: shape (6,).
        floor_height: [m].
        t: times [s], shape (M,), strictly inside the stance (the ratio is 0/0 at the ends).

    Returns:
        shape (..., M) [m].
    """
    t = np.asarray(t, dtype=float)
    rows0 = t[:, None] ** _I
    rows2 = np.where(_I >= 2, _I * (_I - 1) * t[:, None] ** np.maximum(_I - 2, 0), 0.0)
    z = rows0 @ z_coefficients
    zdd = rows2 @ z_coefficients + GRAVITY
    x = horizontal_coefficients @ rows0.T
    xdd = horizontal_coefficients @ rows2.T
    return x - xdd / zdd * (z - floor_height)


def intersection_statistics(
    horizontal_coefficients: np.ndarray,
    z_coefficients: np.ndarray,
    stance_time: float,
    floor_height: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Exact mean (6.27) and mean-square deviation (6.31) of the intersection point.

    The profiles must satisfy (6.9) and the first four rows of (6.18).

    Args:
        horizontal_coefficients: shape (..., 6).
        z_coefficients: shape (6,).

    Returns:
        (mean [m], mean_square_deviation [m²]), each shape (...).
    """
    basis = intersection_basis(z_coefficients, stance_time, floor_height)
    mean, gram = intersection_moments(basis, stance_time)
    q = horizontal_coefficients[..., [1, 4, 5]]
    x_mean = horizontal_coefficients[..., 0] + q @ mean
    ms = np.einsum("...j,jk,...k->...", q, gram, q)
    return x_mean, ms
