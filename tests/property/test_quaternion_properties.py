"""Property-based tests of the unit-quaternion tools (3.14)–(3.44): unit norm and the
angular-velocity maps on random valid inputs; invalid inputs raise ConfigError naming the
field."""

import math

import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st
from property_helpers import (
    BAD_SCALARS,
    PROPERTY,
    assert_config_error,
    bad_arrays,
    finite,
    vectors,
)

from loco_drake.errors import ConfigError
from loco_drake.tools.quaternions import (
    QuaternionTrackingGains,
    QuaternionTrajectory,
    angular_velocity,
    from_axis_angle,
    mapping_matrix,
    normalize,
    project_to_unit,
    quaternion_rate,
    rate_matrix,
    rotation_matrix,
)

AXES = vectors(3, -1.0, 1.0).filter(lambda a: np.linalg.norm(a) > 1e-3)
ANGLES = finite(-10.0, 10.0)
RAW_QUATERNIONS = vectors(4, -2.0, 2.0).filter(lambda q: np.linalg.norm(q) > 1e-3)
UNIT = RAW_QUATERNIONS.map(lambda q: q / np.linalg.norm(q))


@PROPERTY
@given(AXES, ANGLES)
def test_axis_angle_gives_a_unit_rotation_about_the_axis(axis, angle):
    """from_axis_angle gives a unit quaternion whose rotation matrix is orthonormal with
    determinant 1 and leaves the axis fixed."""
    q = from_axis_angle(axis, angle)
    assert abs(np.linalg.norm(q) - 1.0) < 1e-12
    R = rotation_matrix(q)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert abs(np.linalg.det(R) - 1.0) < 1e-12
    u = axis / np.linalg.norm(axis)
    np.testing.assert_allclose(R @ u, u, atol=1e-12)


@PROPERTY
@given(st.lists(RAW_QUATERNIONS, min_size=1, max_size=5))
def test_normalize_gives_unit_norm(qs):
    """normalize returns unit quaternions (one or a batch) in the direction of the input."""
    batch = normalize(np.array(qs))
    np.testing.assert_allclose(np.linalg.norm(batch, axis=-1), 1.0, atol=1e-12)
    for q, n in zip(qs, batch):
        np.testing.assert_allclose(normalize(q), n, atol=1e-15)
        np.testing.assert_allclose(n * np.linalg.norm(q), q, atol=1e-12)


@PROPERTY
@given(UNIT, vectors(3, -5.0, 5.0))
def test_rate_maps_are_consistent(q, omega):
    """For unit ζ: ζ̇ = E ω is tangent (ζᵀζ̇ = 0), ω = 4 Eᵀ ζ̇ recovers ω, EᵀE = ¼ I and the
    mapping matrix Z(ζ) is orthogonal."""
    qd = quaternion_rate(q, omega)
    scale = 1.0 + np.abs(omega).max()
    assert abs(q @ qd) < 1e-12 * scale
    np.testing.assert_allclose(angular_velocity(q, qd), omega, atol=1e-12 * scale)
    E = rate_matrix(q)
    np.testing.assert_allclose(E.T @ E, 0.25 * np.eye(3), atol=1e-12)
    Z = mapping_matrix(q)
    np.testing.assert_allclose(Z.T @ Z, np.eye(4), atol=1e-12)


@PROPERTY
@given(RAW_QUATERNIONS, vectors(4, -3.0, 3.0), vectors(4, -3.0, 3.0))
def test_projection_to_the_unit_sphere(q_nu, qd_nu, qdd_nu):
    """project_to_unit gives a unit ζ, a tangent rate (ζᵀζ̇ = 0) and an acceleration with
    ζᵀζ̈ = -ζ̇ᵀζ̇ (the derivative of the tangency)."""
    q, qd, qdd = project_to_unit(q_nu, qd_nu, qdd_nu)
    assert abs(np.linalg.norm(q) - 1.0) < 1e-12
    scale = (1.0 + np.abs(qd_nu).max() + np.abs(qdd_nu).max()) / np.linalg.norm(q_nu) ** 2
    assert abs(q @ qd) < 1e-12 * scale
    assert abs(q @ qdd + qd @ qd) < 1e-10 * scale**2


@st.composite
def trajectories(draw):
    """2–4 increasing times and random (non-unit, possibly flipped) waypoints."""
    n = draw(st.integers(2, 4))
    gaps = draw(st.lists(finite(0.2, 2.0), min_size=n - 1, max_size=n - 1))
    times = np.concatenate([[draw(finite(-1.0, 1.0))], np.zeros(n - 1)])
    times[1:] = times[0] + np.cumsum(gaps)
    waypoints = np.array(draw(st.lists(RAW_QUATERNIONS, min_size=n, max_size=n)))
    return times, waypoints


@PROPERTY
@given(trajectories(), st.lists(finite(-0.5, 1.5), min_size=1, max_size=4))
def test_trajectory_stays_on_the_unit_sphere(trajectory, fractions):
    """A quaternion trajectory is unit norm at any time (before, inside and after its
    span), its rate is tangent, it passes through its (normalised, unflipped) waypoints
    and it is at rest at both ends."""
    times, waypoints = trajectory
    try:
        traj = QuaternionTrajectory(times, waypoints)
    except ConfigError as exc:  # an ill-conditioned fit is refused, never returned
        assert "ill-conditioned" in str(exc)
        return
    span = times[-1] - times[0]
    ts = times[0] + np.array(fractions) * span
    q, qd, qdd = traj(ts)
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.sum(q * qd, axis=-1), 0.0, atol=1e-9 * (1 + np.abs(qd).max()))
    assume(np.isfinite(qdd).all())
    q_w, _, _ = traj(times)
    np.testing.assert_allclose(np.abs(np.sum(q_w * traj.waypoints, axis=-1)), 1.0, atol=1e-9)
    for t in (times[0], times[-1], -math.inf, math.inf):
        _, qd_end, _ = traj(t)
        np.testing.assert_allclose(qd_end, 0.0, atol=1e-9)


# ------------------------------------------------------------------------ invalid inputs


@PROPERTY
@given(AXES, ANGLES, st.data())
def test_invalid_quaternion_inputs_raise_config_error(axis, angle, data):
    """from_axis_angle, normalize and project_to_unit reject NaN/inf, misshaped, zero or
    non-numeric inputs with a ConfigError naming the argument."""
    if data.draw(st.booleans()):
        assert_config_error(from_axis_angle, "axis", data.draw(
            st.one_of(bad_arrays((3,)), st.just(np.zeros(3)))), angle)
    else:
        assert_config_error(from_axis_angle, "angle", axis, data.draw(BAD_SCALARS))
    assert_config_error(normalize, "q", data.draw(st.one_of(
        bad_arrays((4,)), st.just(np.zeros(4)), st.just(np.ones((2, 3))))))
    args = {"q_nu": np.ones(4), "qd_nu": np.zeros(4), "qdd_nu": np.zeros(4)}
    field = data.draw(st.sampled_from(list(args)))
    args[field] = data.draw(st.one_of(bad_arrays((4,)), st.just(np.ones((2, 4)))))
    if field == "q_nu" and data.draw(st.booleans()):
        args[field] = np.zeros(4)
    assert_config_error(project_to_unit, field, **args)


@PROPERTY
@given(trajectories(), st.data())
def test_invalid_trajectories_raise_config_error(trajectory, data):
    """QuaternionTrajectory rejects NaN, misshaped, unsorted or too few times, NaN,
    misshaped or zero waypoints, and NaN or non-numeric query times, with a ConfigError
    naming the field (infinite query times are valid: the ends are held)."""
    times, waypoints = trajectory
    case = data.draw(st.sampled_from(["times", "waypoints", "unsorted", "zero", "t"]))
    if case == "times":
        bad = data.draw(bad_arrays(times.shape).filter(  # other counts are waypoint errors
            lambda v: not (np.ndim(v) == 1 and len(v) != len(times)
                           and all(isinstance(x, float) for x in np.asarray(v).tolist()))))
        assert_config_error(QuaternionTrajectory, "times", bad, waypoints)
    elif case == "unsorted":
        assert_config_error(QuaternionTrajectory, "times", times[::-1], waypoints)
        assert_config_error(QuaternionTrajectory, "times", times[:1], waypoints[:1])
    elif case == "waypoints":
        bad = data.draw(bad_arrays(waypoints.shape))
        assert_config_error(QuaternionTrajectory, "waypoints", times, bad)
    elif case == "zero":
        zeroed = waypoints.copy()
        zeroed[data.draw(st.integers(0, len(times) - 1))] = 0.0
        assert_config_error(QuaternionTrajectory, "waypoints", times, zeroed)
    else:
        try:
            traj = QuaternionTrajectory(times, waypoints)
        except ConfigError:  # ill-conditioned fits are another test's subject
            return
        bad = data.draw(st.sampled_from([math.nan, None, "soon", [0.0, math.nan]]))
        assert_config_error(traj, "t", bad)
        assert_config_error(traj.non_unit, "t", bad)


@PROPERTY
@given(st.data())
def test_invalid_tracking_gains_raise_config_error(data):
    """QuaternionTrackingGains rejects non-positive, NaN or non-numeric gains and a Δ²
    outside (0, 1) with a ConfigError naming the field."""
    field = data.draw(st.sampled_from(["kp", "kd", "delta_sq"]))
    bad = data.draw(st.one_of(BAD_SCALARS, finite(-10.0, 0.0), st.just(True),
                              st.just(1.0) if field == "delta_sq" else st.just(-1.0)))
    assert_config_error(QuaternionTrackingGains, field, **{field: bad})
