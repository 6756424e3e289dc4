"""Tests of the swing-foot and torso references (loco_drake.walking.swing)."""

import math

import numpy as np
import pytest
from pydrake.math import RotationMatrix

from loco_drake.walking.footstep_generation import straight_walk, turn_in_place
from loco_drake.walking.footsteps import LEFT
from loco_drake.walking.swing import (
    FootReference,
    FootTrajectoryPlanner,
    SwingTrajectory,
    mean_yaw,
    torso_reference,
    yaw_quaternion,
)


def _stairs_swing():
    return SwingTrajectory([0.0, 0.1, 0.0], [0.6, 0.12, 0.24], 0.0, 0.5, 1.0, 1.6, 0.08)


def test_boundary_conditions_and_clearance():
    """Lift-off/touch-down positions with zero velocity and acceleration; at mid-swing z is
    0.08 m above the higher foothold (stairs: +0.24 m)."""
    s = _stairs_swing()
    for t, p_ref in ((1.0, s.start), (1.6, s.target)):
        tt = t + (1e-12 if t == 1.0 else -1e-12)
        p, v, a = s.position(tt)
        np.testing.assert_allclose(p, p_ref, atol=1e-9)
        np.testing.assert_allclose(v, 0.0, atol=1e-8)
        np.testing.assert_allclose(a, 0.0, atol=1e-6)
    assert s.position(1.3)[0][2] == pytest.approx(0.24 + 0.08, abs=1e-12)
    q, w, _wd = s.rotation(1.6)
    np.testing.assert_allclose(q, yaw_quaternion(0.5), atol=1e-12)
    np.testing.assert_allclose(w, 0.0, atol=1e-12)


def test_finite_difference_derivatives():
    """v, a match central differences of p, v; ω, ω̇ match differences of the rotation."""
    s = _stairs_swing()
    h = 1e-6
    for t in np.linspace(1.05, 1.55, 7):
        _p0, v0, a0 = s.position(t)
        pp, vp, _ = s.position(t + h)
        pm, vm, _ = s.position(t - h)
        np.testing.assert_allclose((pp - pm) / (2 * h), v0, atol=1e-6)
        np.testing.assert_allclose((vp - vm) / (2 * h), a0, atol=1e-5)
        q, w, wd = s.rotation(t)
        Rp = RotationMatrix(_quat(s.rotation(t + h)[0])).matrix()
        Rm = RotationMatrix(_quat(s.rotation(t - h)[0])).matrix()
        W = (Rp - Rm) / (2 * h) @ RotationMatrix(_quat(q)).matrix().T
        np.testing.assert_allclose([W[2, 1], W[0, 2], W[1, 0]], w, atol=1e-6)
        np.testing.assert_allclose((s.rotation(t + h)[1] - s.rotation(t - h)[1]) / (2 * h),
                                   wd, atol=1e-4)
        assert w[2] > 0.0  # turning towards yaw 0.5 rad


def _quat(q):
    from pydrake.common.eigen_geometry import Quaternion

    return Quaternion(q)


def test_resolve_is_c2_and_lands_on_new_target():
    """Re-solving at t_c keeps p, v, a continuous at t_c (C²) and lands at the new target at
    rest; before the mid point a new height keeps the clearance condition."""
    s = _stairs_swing()
    for tc, new in ((1.2, [0.7, 0.2, 0.12]), (1.45, [0.5, 0.05, 0.24])):
        r = s.resolve(tc, new)
        for a, b in zip(s.position(tc), r.position(tc)):
            np.testing.assert_allclose(a, b, atol=1e-10)
        p, v, acc = r.position(1.6 - 1e-12)
        np.testing.assert_allclose(p, new, atol=1e-9)
        np.testing.assert_allclose(v, 0.0, atol=1e-7)
        np.testing.assert_allclose(acc, 0.0, atol=1e-4)
    r = s.resolve(1.2, [0.7, 0.2, 0.12])
    assert r.position(1.3)[0][2] == pytest.approx(0.12 + 0.08, abs=1e-12)


def test_mean_yaw_wraps_and_torso_reference():
    """The torso yaw is the mean of the feet's yaws across ±π; rates are averaged."""
    assert mean_yaw(math.radians(170), math.radians(-170)) == pytest.approx(math.pi)
    assert mean_yaw(0.2, 0.4) == pytest.approx(0.3)
    left = FootReference(np.zeros(3), yaw_quaternion(3.0), np.array([0, 0, 0.4, 0, 0, 0.0]),
                         np.array([0, 0, 1.0, 0, 0, 0.0]), False)
    right = FootReference(np.zeros(3), yaw_quaternion(-3.0), np.zeros(6), np.zeros(6), True)
    torso = torso_reference(left, right)
    yaw = 2 * math.atan2(torso.quaternion[3], torso.quaternion[0])
    assert abs(math.remainder(yaw - math.pi, 2 * math.pi)) < 1e-12
    np.testing.assert_allclose(torso.angular_velocity, [0, 0, 0.2])
    np.testing.assert_allclose(torso.angular_acceleration, [0, 0, 0.5])
    assert torso.to_wbc_vector().shape == (7,)


def test_planner_follows_plan_and_resolves_on_adjustment():
    """Over a plan the swing foot leaves its foothold and lands on the (moved) target; the
    stance foot stays at rest; the reference is continuous at the re-solve."""
    plan = straight_walk(num_steps=6, step_length=0.3)
    planner = FootTrajectoryPlanner()
    F = plan.footholds.copy()
    k = 2
    t_lo = plan.step_start(k) + plan.double_support_time
    swing = planner.update(plan, F, t_lo + 0.1, None)
    assert swing[1] == k
    before = planner.references(plan, F, t_lo + 0.2, swing)
    moved = F.copy()
    moved[k + 1] += [0.05, -0.03, 0.0]
    swing2 = planner.update(plan, moved, t_lo + 0.2, swing)
    after = planner.references(plan, moved, t_lo + 0.2, swing2)
    side = plan.sides[k - 1]
    b, a = getattr(before, side), getattr(after, side)
    np.testing.assert_allclose(a.position, b.position, atol=1e-12)
    np.testing.assert_allclose(a.A_WF, b.A_WF, atol=1e-9)
    end = planner.references(plan, moved, plan.step_start(k + 1) - 1e-9, swing2)
    np.testing.assert_allclose(getattr(end, side).position, moved[k + 1], atol=1e-7)
    stance = getattr(after, plan.sides[k])
    assert stance.in_contact and not a.in_contact
    np.testing.assert_allclose(stance.position, F[k])
    np.testing.assert_allclose(stance.V_WF, 0.0)
    arr = after.to_wbc_array()
    assert arr.shape == (2, 19)
    np.testing.assert_allclose(arr[0 if side == LEFT else 1, :3], a.position)


def test_turning_swing_rotates_the_foot_about_z():
    """Turning on the spot: the swing foot turns from its lift-off yaw to the target yaw."""
    plan = turn_in_place(num_steps=6, yaw_per_step=math.radians(30))
    planner = FootTrajectoryPlanner()
    k = 1  # the left foot (foothold 0) swings to foothold 2
    t_lo = plan.step_start(k) + plan.double_support_time
    swing = planner.update(plan, plan.footholds, t_lo + 0.3, None)
    ref = planner.references(plan, plan.footholds, t_lo + 0.3, swing)
    assert plan.sides[0] == LEFT and not ref.left.in_contact and ref.right.in_contact
    assert ref.left.V_WF[2] > 0.1
    np.testing.assert_allclose(ref.left.V_WF[:2], 0.0, atol=1e-12)
    X = ref.left.X_WF
    np.testing.assert_allclose(X.translation(), ref.left.position)
    end = planner.references(plan, plan.footholds, plan.step_start(k + 1) - 1e-9, swing)
    yaw = 2 * math.atan2(end.left.quaternion[3], end.left.quaternion[0])
    assert yaw == pytest.approx(plan.yaws[2], abs=1e-6)


def test_swing_without_turn_matches_the_quaternion_trajectory():
    """Without a yaw change the swing's constant orientation equals the quaternion waypoint
    trajectory through two equal waypoints (3.25–3.30), with zero ω and ω̇."""
    from loco_drake.tools.quaternions import QuaternionTrajectory
    from loco_drake.walking.swing import SwingTrajectory, yaw_quaternion

    swing = SwingTrajectory([0, 0.1, 0], [0.3, 0.1, 0], 0.4, 0.4, 1.0, 1.6)
    reference = QuaternionTrajectory([1.0, 1.6], [yaw_quaternion(0.4)] * 2)
    for t in (1.0, 1.17, 1.3, 1.6):
        q, w, wd = swing.rotation(t)
        np.testing.assert_allclose(q, reference(t)[0], atol=1e-12)
        np.testing.assert_allclose(w, 0.0, atol=1e-12)
        np.testing.assert_allclose(wd, 0.0, atol=1e-12)


def test_closed_form_quintic_matches_the_boundary_value_solve():
    """quintic_to_rest equals the generic solve of (3.3)–(3.4) for the same six conditions,
    and polynomial_state evaluates value and derivatives like polyval."""
    from loco_drake.tools.polynomials import polyval, solve_polynomial
    from loco_drake.walking.swing import polynomial_state, quintic_to_rest

    rng = np.random.default_rng(3)
    for _ in range(20):
        p0, v0, a0, p1 = rng.normal(size=4)
        T = rng.uniform(0.05, 1.0)
        expected = solve_polynomial([(0.0, 0, p0), (0.0, 1, v0), (0.0, 2, a0),
                                     (T, 0, p1), (T, 1, 0.0), (T, 2, 0.0)], 5)
        coeffs = quintic_to_rest(p0, v0, a0, p1, T)
        np.testing.assert_allclose(coeffs, expected, rtol=1e-9, atol=1e-9 / T**5)
        tau = rng.uniform(0.0, T)
        for d, value in enumerate(polynomial_state(coeffs, tau)):
            assert value == pytest.approx(polyval(coeffs, tau, d), rel=1e-12, abs=1e-9)
