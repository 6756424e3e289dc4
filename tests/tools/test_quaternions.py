"""Tests of the quaternion tools (3.14)-(3.44), checked against Drake and finite differences."""

import numpy as np
import pytest
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RotationMatrix

from loco_drake.errors import ConfigError
from loco_drake.tools.quaternions import (
    QuaternionTrackingGains,
    QuaternionTrajectory,
    angular_acceleration,
    angular_velocity,
    arc_length,
    from_axis_angle,
    mapping_matrix,
    normalize,
    project_to_unit,
    quaternion_acceleration,
    quaternion_rate,
    regulation_acceleration,
    relative,
    rotation_angle,
    rotation_matrix,
    tracking_acceleration,
    unflip_waypoints,
)


def _random_unit(rng, n=None):
    return normalize(rng.normal(size=(4,) if n is None else (n, 4)))


def _drake_R(q):
    return RotationMatrix(Quaternion(np.asarray(q) / np.linalg.norm(q))).matrix()


def _trajectory():
    rng = np.random.default_rng(7)
    wps = [from_axis_angle(rng.normal(size=3), a) for a in (0.0, 1.2, -2.0, 2.5)]
    wps[2] = -wps[2]  # an antipode the trajectory must unflip
    return QuaternionTrajectory([0.0, 0.6, 1.1, 2.0], wps)


def test_rotation_matrix_matches_drake():
    """R(ζ) (3.21) equals pydrake RotationMatrix(Quaternion(w,x,y,z)) for 20 random ζ and -ζ."""
    rng = np.random.default_rng(0)
    for q in _random_unit(rng, 20):
        np.testing.assert_allclose(rotation_matrix(q), _drake_R(q), atol=1e-12)
        np.testing.assert_allclose(rotation_matrix(-q), _drake_R(q), atol=1e-12)


def test_mapping_matrix_is_orthogonal_product_and_relative_rotation():
    """Z(a) is orthogonal, Z(a) b equals Drake's a*b, and R(Z(a)ᵀ b) = R(a)ᵀ R(b) (3.18-3.20)."""
    rng = np.random.default_rng(1)
    for a, b in zip(_random_unit(rng, 10), _random_unit(rng, 10)):
        z = mapping_matrix(a)
        np.testing.assert_allclose(z.T @ z, np.eye(4), atol=1e-12)
        product = Quaternion(a).multiply(Quaternion(b)).wxyz()
        np.testing.assert_allclose(z @ b, product, atol=1e-12)
        np.testing.assert_allclose(
            rotation_matrix(relative(a, b)), rotation_matrix(a).T @ rotation_matrix(b), atol=1e-12
        )


def test_arc_length_is_half_the_rotation_angle():
    """arc_length(1, ζ(u, θ)) = θ/2 (3.24); rotation_angle is θ for ζ and for -ζ."""
    q = from_axis_angle([1.0, 2.0, -0.5], 1.3)
    assert arc_length([1, 0, 0, 0], q) == pytest.approx(0.65, abs=1e-12)
    assert rotation_angle([1, 0, 0, 0], -q) == pytest.approx(1.3, abs=1e-12)
    assert arc_length(q, q) == 0.0


def test_unflip_takes_nearer_antipodes():
    """After (3.25) every consecutive pair has a non-negative dot product; rotations unchanged."""
    rng = np.random.default_rng(2)
    wps = _random_unit(rng, 12)
    out = unflip_waypoints(wps)
    assert np.all(np.sum(out[1:] * out[:-1], axis=1) >= 0.0)
    for a, b in zip(wps, out):
        np.testing.assert_allclose(rotation_matrix(a), rotation_matrix(b), atol=1e-12)


def test_trajectory_meets_waypoints_and_rests_at_ends():
    """The trajectory passes the waypoint orientations, starts/ends at rest, and holds outside."""
    traj = _trajectory()
    for t, w in zip(traj.times, traj.waypoints):
        q, _, _ = traj(t)
        assert rotation_angle(q, w) < 1e-7
    for t in (traj.start_time, traj.end_time, -1.0, 5.0):
        _, qd, qdd = traj(t)
        assert np.abs(qd).max() < 1e-9 and np.abs(qdd).max() < 1e-9


def test_trajectory_is_unit_and_derivatives_match_finite_differences():
    """On 50 times: ‖ζ‖=1, ζᵀζ̇=0, ζᵀζ̈=-ζ̇ᵀζ̇ (3.15, 3.27, 3.29), and central differences of
    ζ and ζ̇ match ζ̇ and ζ̈ to 1e-6; the printed (3.30) without the middle term misses by more."""
    traj = _trajectory()
    ts = np.linspace(0.05, 1.95, 50)
    q, qd, qdd = traj(ts)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.sum(q * qd, axis=1), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.sum(q * qdd, axis=1), -np.sum(qd * qd, axis=1), atol=1e-10)
    h = 1e-5
    qp, qdp, _ = traj(ts + h)
    qm, qdm, _ = traj(ts - h)
    np.testing.assert_allclose((qp - qm) / (2 * h), qd, atol=1e-6)
    np.testing.assert_allclose((qdp - qdm) / (2 * h), qdd, atol=1e-6)
    q_nu, _qd_nu, qdd_nu = traj.non_unit(ts)
    n = np.linalg.norm(q_nu, axis=1, keepdims=True)
    printed = -np.sum(qd * qd, axis=1, keepdims=True) * q + (
        qdd_nu - q * np.sum(q * qdd_nu, axis=1, keepdims=True)
    ) / n
    assert np.abs(printed - qdd).max() > 1e-3


def test_batched_projection_equals_single():
    """project_to_unit on a (k, 4) batch equals k single calls."""
    rng = np.random.default_rng(3)
    a, b, c = rng.normal(size=(3, 5, 4))
    batch = project_to_unit(a, b, c)
    for i in range(5):
        for got, one in zip(batch, project_to_unit(a[i], b[i], c[i])):
            np.testing.assert_allclose(got[i], one, atol=1e-14)


def test_angular_velocity_and_acceleration_match_drake_finite_differences():
    """ω_W = 4Eᵀζ̇ (3.39) equals vee(Ṙ Rᵀ) with Ṙ from central differences of Drake's
    RotationMatrix (to 1e-6 rad/s); ω̇ (3.42) equals central differences of ω (to 1e-5);
    (3.41) and (3.44) invert (3.39) and (3.42) to 1e-12."""
    traj = _trajectory()
    h = 1e-5
    for t in np.linspace(0.1, 1.9, 15):
        q, qd, qdd = traj(t)
        r_dot = (_drake_R(traj(t + h)[0]) - _drake_R(traj(t - h)[0])) / (2 * h)
        w_skew = r_dot @ _drake_R(q).T
        w_fd = np.array([w_skew[2, 1], w_skew[0, 2], w_skew[1, 0]])
        w = angular_velocity(q, qd)
        np.testing.assert_allclose(w, w_fd, atol=1e-6)
        wp = angular_velocity(*traj(t + h)[:2])
        wm = angular_velocity(*traj(t - h)[:2])
        wd = angular_acceleration(q, qd, qdd)
        np.testing.assert_allclose(wd, (wp - wm) / (2 * h), atol=1e-5)
        np.testing.assert_allclose(quaternion_rate(q, w), qd, atol=1e-12)
        np.testing.assert_allclose(quaternion_acceleration(q, w, wd), qdd, atol=1e-12)


def _simulate(q, qd, accel, t_end, dt=1e-3):
    """RK4 on (ζ, ζ̇) without renormalisation; returns final state and worst constraint drift."""
    drift = 0.0
    t = 0.0
    for _ in range(round(t_end / dt)):
        def f(t, x):
            return np.concatenate((x[4:], accel(t, x[:4], x[4:])))

        x = np.concatenate((q, qd))
        k1 = f(t, x)
        k2 = f(t + dt / 2, x + dt / 2 * k1)
        k3 = f(t + dt / 2, x + dt / 2 * k2)
        k4 = f(t + dt, x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += dt
        q, qd = x[:4], x[4:]
        drift = max(drift, abs(q @ q - 1.0), abs(q @ qd))
    return q, qd, drift


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_regulation_converges_from_large_error_and_stays_unit(sign):
    """From a 170° rotation error with an initial spin (and from its antipode), the law
    (3.31) integrated by RK4 (1 ms, no renormalisation) brings the rotation error below
    1e-3 rad within 1.5 s, while |ζᵀζ - 1| and |ζᵀζ̇| stay below 1e-6."""
    rng = np.random.default_rng(4)
    q_ref = _random_unit(rng)
    q0 = sign * relative(np.array([q_ref[0], *-q_ref[1:]]), from_axis_angle([0.3, -1, 0.5], 2.97))
    assert rotation_angle(q0, q_ref) == pytest.approx(2.97, abs=1e-9)
    qd0 = quaternion_rate(q0, [1.0, -2.0, 0.5])
    gains = QuaternionTrackingGains.from_eigenvalues(-8.0, -10.0)
    q, _qd, drift = _simulate(
        q0, qd0, lambda t, q, qd: regulation_acceleration(q, qd, q_ref, gains), 1.5
    )
    assert rotation_angle(q, q_ref) < 1e-3
    assert drift < 1e-6


def test_tracking_feedforward_is_exact_on_the_reference():
    """On the reference (ζ = ζ_ref, ζ̇ = ζ̇_ref, either antipode) (3.38) returns ζ̈_ref to 1e-10."""
    traj = _trajectory()
    gains = QuaternionTrackingGains()
    for t in np.linspace(0.1, 1.9, 9):
        q, qd, qdd = traj(t)
        np.testing.assert_allclose(tracking_acceleration(q, qd, q, qd, qdd, gains), qdd, atol=1e-10)
        np.testing.assert_allclose(
            tracking_acceleration(-q, -qd, q, qd, qdd, gains), -qdd, atol=1e-10
        )


def test_tracking_converges_to_a_moving_reference():
    """Starting 90° off the moving trajectory, the tracking law (3.32-3.38) with eigenvalues
    -8, -10 brings the rotation error below 1e-3 rad by the end (2 s); the constraint drift
    of RK4 at 1 ms without renormalisation stays below 1e-5."""
    traj = _trajectory()
    q_ref0 = traj(0.0)[0]
    q0 = mapping_matrix(q_ref0) @ from_axis_angle([1.0, 1.0, 0.0], np.pi / 2)
    gains = QuaternionTrackingGains.from_eigenvalues(-8.0, -10.0)

    half_step = 0.5e-3
    refs = traj(np.arange(0.0, 2.0 + half_step, half_step))  # reference on the RK4 stage grid

    def accel(t, q, qd):
        i = round(t / half_step)
        return tracking_acceleration(q, qd, refs[0][i], refs[1][i], refs[2][i], gains)

    q, _, drift = _simulate(q0, np.zeros(4), accel, 2.0)
    assert rotation_angle(q, traj(2.0)[0]) < 1e-3
    assert drift < 1e-5


def test_invalid_inputs_raise():
    """Non-increasing times, a zero waypoint, bad gains and a zero axis raise ConfigError."""
    w = [[1, 0, 0, 0], [0, 1, 0, 0]]
    with pytest.raises(ConfigError):
        QuaternionTrajectory([0.0, 0.0], w)
    with pytest.raises(ConfigError):
        QuaternionTrajectory([0.0, 1.0], [[1, 0, 0, 0], [0, 0, 0, 0]])
    with pytest.raises(ConfigError):
        QuaternionTrajectory([0.0, 1.0, 2.0], w)
    with pytest.raises(ConfigError):
        QuaternionTrackingGains(kp=-1.0)
    with pytest.raises(ConfigError):
        QuaternionTrackingGains(delta_sq=0.0)
    with pytest.raises(ConfigError):
        from_axis_angle([0, 0, 0], 1.0)
