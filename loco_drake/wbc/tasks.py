"""Whole-body tasks ``d_i = D_i u`` (4.8) over ``u = [τ_act; p]`` and their cost blocks (4.30).

With ``Q = M⁻¹ [B, J_c,Lᵀ E, J_c,Rᵀ E]`` and ``v̇_0 = -M⁻¹ n`` the generalized acceleration
is ``v̇ = Q u + v̇_0`` (4.7).  A frame with Jacobian ``J`` and bias ``J̇ v`` then has the
acceleration ``J Q u + J v̇_0 + J̇ v``, so the task that asks for ``a_des`` is

    D = J Q,   d = a_des - J v̇_0 - J̇ v                         (4.21), (4.24), (4.27)

Each task's cost is ``½ ‖D u - d‖²_W``, i.e. the blocks (4.30)

    H_i = D_iᵀ W_i D_i,   f_i = -D_iᵀ W_i d_i                     (cost ½ uᵀHu + fᵀu)

(Drake's ``QuadraticCost`` sign convention; the thesis writes ``-f_QPᵀ u``).

Desired accelerations (all world frame, Drake's spatial order [angular; linear]):

* CoM wrench (4.11)-(4.13): ``[τ_des; F_ext,des]`` about the CoM from the contact forces,
  ``τ_des = L̇_ref - k_l (L - L_ref)`` (4.10);
* stance foot: zero spatial acceleration; swing foot: PD tracking of position (4.16) and
  of the quaternion (3.34)/(3.38) mapped to ``ω̇`` by (4.17);
* torso orientation (4.25); posture regulation (4.26); damping ``u → 0`` (4.28).
"""

from __future__ import annotations

import numpy as np

from loco_drake.tools.quaternions import (
    QuaternionTrackingGains,
    angular_acceleration,
    quaternion_acceleration,
    quaternion_rate,
    tracking_acceleration,
)


def task_cost(D: np.ndarray, d: np.ndarray, weight) -> tuple[np.ndarray, np.ndarray]:
    """Cost blocks ``(H_i, f_i) = (Dᵀ W D, -Dᵀ W d)`` (4.30) for a diagonal ``W``.

    Args:
        D: Task matrix (m, n_u).
        d: Desired task vector (m,).
        weight: Scalar or (m,) diagonal of ``W`` (>= 0).
    """
    w = np.broadcast_to(np.asarray(weight, dtype=float), (D.shape[0],))
    WD = w[:, None] * D
    return D.T @ WD, -(WD.T @ d)


def contact_wrench_map(corner_positions: np.ndarray, edges: np.ndarray, point) -> np.ndarray:
    """Map ``A`` (6, n_corners · n_edges) from magnitudes to the wrench about ``point``.

    Rows are Drake's spatial-force order ``[τ; F]`` (the thesis writes (4.11) as
    ``[F; τ]``): ``F = Σ_c U p_c`` and ``τ = Σ_c (p_WC - p_WP) × U p_c`` (4.12)-(4.13).

    Args:
        corner_positions: (n_corners, 3) contact points in world [m], in magnitude order.
        edges: (3, n_edges) pyramid edge unit vectors.
        point: (3,) reference point ``P`` in world [m] (the CoM for (4.12)).
    """
    r = np.asarray(corner_positions, dtype=float) - np.asarray(point, dtype=float)
    rx, ry, rz = r[:, 0:1], r[:, 1:2], r[:, 2:3]
    ux, uy, uz = edges[0:1], edges[1:2], edges[2:3]
    out = np.empty((6, r.shape[0] * edges.shape[1]))
    out[0] = (ry * uz - rz * uy).ravel()  # (r × u)_x for every corner/edge pair
    out[1] = (rz * ux - rx * uz).ravel()
    out[2] = (rx * uy - ry * ux).ravel()
    out[3:6] = np.tile(edges, (1, r.shape[0]))
    return out


def contact_wrench(corner_positions: np.ndarray, edges: np.ndarray, point, forces) -> np.ndarray:
    """Wrench ``[τ; F]`` (6,) about ``point`` of the magnitudes ``forces`` (n_c · n_e,)."""
    f = np.asarray(forces, dtype=float).reshape(-1, edges.shape[1]) @ edges.T  # (n_c, 3)
    r = np.asarray(corner_positions, dtype=float) - np.asarray(point, dtype=float)
    torque = np.array([
        np.dot(r[:, 1], f[:, 2]) - np.dot(r[:, 2], f[:, 1]),
        np.dot(r[:, 2], f[:, 0]) - np.dot(r[:, 0], f[:, 2]),
        np.dot(r[:, 0], f[:, 1]) - np.dot(r[:, 1], f[:, 0]),
    ])
    return np.concatenate((torque, f.sum(axis=0)))


def angular_momentum_torque(L, L_ref, L_ref_dot, gain: float) -> np.ndarray:
    """Desired torque about the CoM ``L̇_ref - k_l (L - L_ref)`` [N m] (4.10)."""
    return np.asarray(L_ref_dot) - gain * (np.asarray(L) - np.asarray(L_ref))


def pd_acceleration(x, xd, x_ref, xd_ref, xdd_ref, stiffness: float, damping: float):
    """Second-order tracking ``ẍ_ref - k_p (x - x_ref) - k_d (ẋ - ẋ_ref)`` (4.16), (4.26).

    With eigenvalues ``λ1, λ2 < 0``: ``k_p = λ1 λ2`` and ``k_d = -(λ1 + λ2)``.
    """
    return xdd_ref - stiffness * (x - x_ref) - damping * (xd - xd_ref)


def orientation_acceleration(
    quaternion, omega, quaternion_ref, omega_ref, omega_dot_ref, gains: QuaternionTrackingGains
) -> np.ndarray:
    """Desired world angular acceleration ``ω̇_des`` [rad/s²] tracking an orientation.

    The quaternion reference and its derivatives come from ``(ω_ref, ω̇_ref)`` by (3.41),
    (3.44); quaternion tracking (3.34)-(3.38) gives ``ζ̈_des`` and (3.42)/(4.17), (4.25)
    map it to ``ω̇_des = 4 Eᵀ (ζ̈_des - Ė ω)``.

    Args:
        quaternion, omega: Current orientation ``[w, x, y, z]`` and ``ω_W`` [rad/s].
        quaternion_ref, omega_ref, omega_dot_ref: Reference orientation, ``ω`` [rad/s] and
            ``ω̇`` [rad/s²].
        gains: Quaternion tracking gains.
    """
    qd = quaternion_rate(quaternion, omega)
    qd_ref = quaternion_rate(quaternion_ref, omega_ref)
    qdd_ref = quaternion_acceleration(quaternion_ref, omega_ref, omega_dot_ref)
    qdd_des = tracking_acceleration(quaternion, qd, quaternion_ref, qd_ref, qdd_ref, gains)
    return angular_acceleration(quaternion, qd, qdd_des)


def frame_task(J: np.ndarray, bias: np.ndarray, Q: np.ndarray, vdot0: np.ndarray, a_des):
    """Acceleration task of a frame (4.21)/(4.24): ``D = J Q``, ``d = a_des - J v̇_0 - J̇ v``.

    Args:
        J: (m, n_v) Jacobian; bias: (m,) ``J̇ v``; Q: (n_v, n_u); vdot0: (n_v,) ``-M⁻¹ n``;
        a_des: (m,) desired acceleration.
    """
    return J @ Q, np.asarray(a_des, dtype=float) - J @ vdot0 - bias


def damping_task(size: int) -> tuple[np.ndarray, np.ndarray]:
    """Regularisation ``u_des = 0`` (4.28): ``(I, 0)``."""
    return np.eye(size), np.zeros(size)
