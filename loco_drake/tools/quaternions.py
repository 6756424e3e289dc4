"""Unit quaternions: mapping matrices, smooth waypoint trajectories, tracking control and
maps to angular velocity/acceleration (3.14)-(3.44).

Convention (Drake's): ``ζ = [w, x, y, z] = [η; ε]`` with scalar part first, Hamilton
product, and ``R(ζ) = R_WB`` the orientation of a body B in the world W, so that
``RotationMatrix(Quaternion(ζ))`` of pydrake equals :func:`rotation_matrix` (3.21).
Angular velocities are world-frame ``ω_W`` (``Ṙ_WB = [ω_W×] R_WB``), for which
``ζ̇ = ½ [0; ω_W] ⊗ ζ``; this fixes the sign of the ``[ε×]`` block of ``E`` (3.40).

Every function takes plain arrays; quaternions need not be renormalised by the caller
where a function says so, but the tracking and angular maps assume unit inputs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.polynomials import polyval, solve_polynomial
from loco_drake.tools.validation import as_finite_array, check_positive, short_repr

#: Below this norm a non-unit quaternion cannot be projected onto the unit sphere.
_MIN_NORM = 1e-9


def skew(v) -> np.ndarray:
    """Cross-product matrix ``[v×]`` with ``[v×] u = v × u``."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def from_axis_angle(axis, angle: float) -> np.ndarray:
    """``ζ = [cos(θ/2); sin(θ/2) u]`` (3.16) for a rotation by ``angle`` [rad] about ``axis``."""
    axis = as_finite_array("axis", axis, (3,))
    angle = as_finite_array("angle", angle, ())
    norm = np.linalg.norm(axis)
    if norm == 0.0:
        raise ConfigError(f"axis={axis.tolist()!r} must be non-zero")
    half = 0.5 * float(angle)
    return np.concatenate(([np.cos(half)], np.sin(half) * axis / norm))


def normalize(q) -> np.ndarray:
    """``q / ‖q‖`` along the last axis (``(4,)`` or ``(..., 4)``); raises ConfigError for a
    (near) zero, non-finite or misshaped quaternion."""
    q = as_finite_array("q", q)
    if q.ndim == 0 or q.shape[-1] != 4:
        raise ConfigError(f"q has shape {q.shape}, expected (4,) or (..., 4)")
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n < _MIN_NORM):
        raise ConfigError(f"q={short_repr(q)} has (near) zero norm")
    return q / n


def rotation_matrix(q) -> np.ndarray:
    """``R(ζ) = 2(η² I + ε εᵀ + η [ε×]) - I`` (3.21) for a unit quaternion ``[w, x, y, z]``."""
    eta, eps = q[0], np.asarray(q[1:], dtype=float)
    return 2.0 * (eta * eta * np.eye(3) + np.outer(eps, eps) + eta * skew(eps)) - np.eye(3)


def mapping_matrix(q) -> np.ndarray:
    """Quaternion mapping matrix ``Z(ζ)`` (3.17): ``Z(a) b = a ⊗ b``; orthogonal for unit ``a``.

    ``Z`` is linear in its argument, so ``Ż = Z(ζ̇)`` and ``Z̈ = Z(ζ̈)``.
    """
    w, x, y, z = q
    return np.array([[w, -x, -y, -z], [x, w, -z, y], [y, z, w, -x], [z, -y, x, w]])


def relative(q_a, q_b) -> np.ndarray:
    """Relative quaternion ``Z(ζ_a)ᵀ ζ_b = ζ_a* ⊗ ζ_b`` (3.19), i.e. ``R_a R_b`` ↔ ``R_aᵀ R_b``."""
    return mapping_matrix(q_a).T @ np.asarray(q_b, dtype=float)


def arc_length(q_a, q_b) -> float:
    """Arc length ``acos(ζ_aᵀ ζ_b)`` [rad] on the unit hypersphere (3.24).

    Half the rotation angle when ``ζ_aᵀ ζ_b >= 0``; use :func:`rotation_angle` for the
    antipode-independent angle.
    """
    return float(np.arccos(np.clip(np.dot(q_a, q_b), -1.0, 1.0)))


def rotation_angle(q_a, q_b) -> float:
    """Angle [rad] of the rotation between two orientations, in ``[0, π]``."""
    return 2.0 * float(np.arccos(min(1.0, abs(float(np.dot(q_a, q_b))))))


def unflip_waypoints(waypoints) -> np.ndarray:
    """Swap each waypoint to the antipode nearer its (already processed) predecessor (3.25)."""
    out = np.array(waypoints, dtype=float)
    for i in range(1, len(out)):
        if out[i - 1] @ out[i] < 0.0:
            out[i] = -out[i]
    return out


def project_to_unit(q_nu, qd_nu, qdd_nu) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Consistent projection of a non-unit quaternion path onto the unit sphere (3.26)-(3.30).

    With ``n = ‖ζ_NU‖``: ``ζ = ζ_NU / n``, ``ζ̇ = (I - ζζᵀ) ζ̇_NU / n`` and the exact
    derivative ``ζ̈ = -(ζ̇ᵀζ̇) ζ - 2 ζ̇ (ζᵀ ζ̇_NU)/n + (I - ζζᵀ) ζ̈_NU / n`` (the printed
    (3.30) lacks the middle term).  Works on ``(4,)`` or batched ``(..., 4)`` arrays.
    """
    q_nu, qd_nu, qdd_nu = (
        as_finite_array(name, value)
        for name, value in (("q_nu", q_nu), ("qd_nu", qd_nu), ("qdd_nu", qdd_nu))
    )
    if q_nu.ndim == 0 or q_nu.shape[-1] != 4:
        raise ConfigError(f"q_nu has shape {q_nu.shape}, expected (4,) or (..., 4)")
    for name, value in (("qd_nu", qd_nu), ("qdd_nu", qdd_nu)):
        if value.shape != q_nu.shape:
            raise ConfigError(f"{name} has shape {value.shape}, expected {q_nu.shape} like q_nu")
    n = np.linalg.norm(q_nu, axis=-1, keepdims=True)
    if np.any(n < _MIN_NORM):
        raise ConfigError(
            f"q_nu={short_repr(q_nu)}: the non-unit quaternion path passes through the origin "
            "(near-zero norm); cannot project"
        )
    q = q_nu / n
    radial_rate = np.sum(q * qd_nu, axis=-1, keepdims=True)
    qd = (qd_nu - q * radial_rate) / n
    tangent_acc = (qdd_nu - q * np.sum(q * qdd_nu, axis=-1, keepdims=True)) / n
    qdd = -np.sum(qd * qd, axis=-1, keepdims=True) * q - 2.0 * qd * radial_rate / n + tangent_acc
    return q, qd, qdd


class QuaternionTrajectory:
    """Smooth unit-quaternion path through timed waypoints (3.25)-(3.30).

    The waypoints are normalised and unflipped (3.25); the four components are interpolated
    by one polynomial of order ``N + 3`` through all ``N`` waypoints with zero velocity and
    acceleration at both ends (in normalised time, for conditioning), and the result is
    projected onto the unit sphere with exact derivatives.  Before the first and after the
    last time the end orientation is held at rest.  One global polynomial suits a few
    waypoints (up to about 10; beyond that the condition matrix is rejected as
    ill-conditioned with a ConfigError): chain trajectories for longer paths.

    Args:
        times: Strictly increasing waypoint times ``(N,)`` [s], ``N >= 2``.
        waypoints: Waypoint quaternions ``(N, 4)`` ``[w, x, y, z]`` (normalised here).
    """

    def __init__(self, times, waypoints) -> None:
        times = as_finite_array("times", times, (None,))
        waypoints = as_finite_array("waypoints", waypoints, (times.size, 4))
        if times.size < 2:
            raise ConfigError(f"times={times.tolist()!r} needs at least 2 waypoints")
        if np.any(np.diff(times) <= 0.0):
            raise ConfigError(f"times={times.tolist()!r} must be strictly increasing")
        small = np.flatnonzero(np.linalg.norm(waypoints, axis=1) < _MIN_NORM)
        if small.size:
            i = int(small[0])
            raise ConfigError(f"waypoints[{i}]={waypoints[i].tolist()!r} has (near) zero norm")
        self._t0, self._duration = float(times[0]), float(times[-1] - times[0])
        self.waypoints = unflip_waypoints(normalize(waypoints))
        self.times = times
        tau = (times - self._t0) / self._duration
        rest = np.zeros(4)
        conditions = [(t, 0, w) for t, w in zip(tau, self.waypoints)]
        conditions += [(0.0, 1, rest), (0.0, 2, rest), (1.0, 1, rest), (1.0, 2, rest)]
        # (N + 4, 4) coefficients in normalised time tau = (t - t0) / duration.
        self.coeffs = solve_polynomial(conditions, times.size + 3)

    @property
    def start_time(self) -> float:
        """Time of the first waypoint [s]."""
        return self._t0

    @property
    def end_time(self) -> float:
        """Time of the last waypoint [s]."""
        return self._t0 + self._duration

    def non_unit(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Euclidean (non-unit) interpolant ``ζ_NU, ζ̇_NU, ζ̈_NU`` at scalar or ``(k,)`` times.

        Times outside ``[start_time, end_time]`` (also ±inf) hold the end orientations; NaN
        or non-numeric times raise :class:`ConfigError`.
        """
        try:
            t_arr = np.asarray(t, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"t={short_repr(t)} is not a time") from exc
        if np.isnan(t_arr).any():
            raise ConfigError(f"t={short_repr(t)} contains NaN")
        tau = (t_arr - self._t0) / self._duration
        inside = ((tau >= 0.0) & (tau <= 1.0))[..., None]
        tau = np.clip(tau, 0.0, 1.0)
        d = self._duration
        q = polyval(self.coeffs, tau)
        qd = np.where(inside, polyval(self.coeffs, tau, 1) / d, 0.0)
        qdd = np.where(inside, polyval(self.coeffs, tau, 2) / d**2, 0.0)
        return q, qd, qdd

    def __call__(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unit quaternion, its rate [1/s] and acceleration [1/s²] at scalar or ``(k,)`` times."""
        return project_to_unit(*self.non_unit(t))


@dataclass(frozen=True)
class QuaternionTrackingGains:
    """Gains of the quaternion regulation/tracking law (3.31)/(3.34).

    Attributes:
        kp: Proportional gain on the arc length [1/s²], > 0.
        kd: Damping gain on the quaternion rate [1/s], > 0.
        delta_sq: Regulariser ``Δ²`` of the tangential unit vector, ``0 < Δ² ≪ 1`` [-].
    """

    kp: float = 100.0
    kd: float = 20.0
    delta_sq: float = 1e-8

    def __post_init__(self) -> None:
        check_positive("kp", self.kp)
        check_positive("kd", self.kd)
        number = isinstance(self.delta_sq, (int, float, np.floating))
        if not number or isinstance(self.delta_sq, bool) or not 0.0 < self.delta_sq < 1.0:
            raise ConfigError(f"delta_sq={self.delta_sq!r} must lie in (0, 1)")

    @classmethod
    def from_eigenvalues(cls, lambda1: float, lambda2: float, delta_sq: float = 1e-8):
        """Gains whose linearised arc-length dynamics have eigenvalues ``λ1, λ2`` (< 0):
        ``kp = λ1 λ2``, ``kd = -(λ1 + λ2)`` (Sec. 3.2)."""
        from loco_drake.tools.pole_placement import second_order_gains

        k1, k2 = second_order_gains(lambda1, lambda2)
        return cls(kp=-k1, kd=-k2, delta_sq=delta_sq)


def regulation_acceleration(q, qd, q_ref, gains: QuaternionTrackingGains) -> np.ndarray:
    """Regulation law (3.31) towards a fixed ``ζ_ref`` (flipped to the nearer antipode, 3.32).

    ``ζ̈_des = -(ζ̇ᵀζ̇) ζ + k_p acos(ζ_refᵀζ) u_tang - k_d ζ̇`` with the tangential unit vector
    ``u_tang = (I - ζζᵀ) ζ_ref / sqrt(ζ_refᵀ (I - ζζᵀ) ζ_ref + Δ²)``.
    """
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)
    q_ref = np.asarray(q_ref, dtype=float)
    c = float(q_ref @ q)
    if c < 0.0:
        q_ref, c = -q_ref, -c
    tangent = q_ref - q * c  # (I - ζζᵀ) ζ_ref
    u_tang = tangent / np.sqrt(tangent @ tangent + gains.delta_sq)
    arc = np.arccos(min(c, 1.0))
    return -(qd @ qd) * q + gains.kp * arc * u_tang - gains.kd * qd


def tracking_acceleration(
    q, qd, q_ref, qd_ref, qdd_ref, gains: QuaternionTrackingGains
) -> np.ndarray:
    """Desired quaternion acceleration tracking ``[ζ_ref, ζ̇_ref, ζ̈_ref]`` (3.32)-(3.38).

    The reference is flipped to the antipode nearer ``ζ`` (3.32)-(3.33); the relative
    quaternion ``ζ_rel = Z_refᵀ ζ`` (3.35) and its rate (3.36) are regulated to
    ``[1, 0, 0, 0]`` by (3.34), and (3.37) is solved for ``ζ̈`` (3.38):
    ``ζ̈_des = Z_ref (ζ̈_rel,des - Z̈_refᵀ ζ - 2 Ż_refᵀ ζ̇)``.

    Args:
        q, qd: Current unit quaternion and its rate [1/s].
        q_ref, qd_ref, qdd_ref: Reference quaternion, rate [1/s] and acceleration [1/s²].
        gains: Regulation gains.

    Returns:
        ``ζ̈_des`` (4,) [1/s²].
    """
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)
    sign = 1.0 if float(np.dot(q_ref, q)) >= 0.0 else -1.0
    z = sign * mapping_matrix(q_ref)
    zd = sign * mapping_matrix(qd_ref)
    zdd = sign * mapping_matrix(qdd_ref)
    q_rel = z.T @ q
    qd_rel = zd.T @ q + z.T @ qd
    qdd_rel_des = regulation_acceleration(q_rel, qd_rel, _IDENTITY, gains)
    return z @ (qdd_rel_des - zdd.T @ q - 2.0 * (zd.T @ qd))


_IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


def rate_matrix(q) -> np.ndarray:
    """``E(ζ) = ½ [-εᵀ; η I - [ε×]]`` (4x3) with ``ζ̇ = E ω_W`` (3.40)-(3.41), world frame.

    ``E`` is linear in ``ζ`` (so ``Ė = E(ζ̇)``, 3.43) and ``EᵀE = ¼ I`` for unit ``ζ``.
    """
    eta, ex, ey, ez = q
    return 0.5 * np.array([[-ex, -ey, -ez], [eta, ez, -ey], [-ez, eta, ex], [ey, -ex, eta]])


def angular_velocity(q, qd) -> np.ndarray:
    """World-frame angular velocity ``ω_W = 4 Eᵀ ζ̇`` (3.39) [rad/s]."""
    return 4.0 * (rate_matrix(q).T @ np.asarray(qd, dtype=float))


def quaternion_rate(q, omega) -> np.ndarray:
    """Quaternion rate ``ζ̇ = E ω_W`` (3.41) [1/s]."""
    return rate_matrix(q) @ np.asarray(omega, dtype=float)


def angular_acceleration(q, qd, qdd) -> np.ndarray:
    """World-frame angular acceleration ``ω̇ = 4 Eᵀ (ζ̈ - Ė ω)`` (3.42) [rad/s²]."""
    omega = angular_velocity(q, qd)
    return 4.0 * (rate_matrix(q).T @ (np.asarray(qdd, dtype=float) - rate_matrix(qd) @ omega))


def quaternion_acceleration(q, omega, omega_dot) -> np.ndarray:
    """Quaternion acceleration ``ζ̈ = Ė ω + E ω̇`` (3.44) with ``Ė = E(ζ̇)``, ``ζ̇ = E ω``."""
    omega = np.asarray(omega, dtype=float)
    qd = quaternion_rate(q, omega)
    return rate_matrix(qd) @ omega + rate_matrix(q) @ np.asarray(omega_dot, dtype=float)
