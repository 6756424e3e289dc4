"""Tests of the whole-body walking DCM planner (loco_drake.walking.walking_plan)."""

import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from loco_drake.errors import ConfigError
from loco_drake.robots import load_robot_config
from loco_drake.walking.dcm_plan import first_affected_transition
from loco_drake.walking.footstep_generation import FootstepLimits, curved_walk, straight_walk
from loco_drake.walking.footsteps import LEFT
from loco_drake.walking.gait import gait_phase
from loco_drake.walking.walking_plan import (
    WalkingDcmPlanner,
    WalkingPlanParams,
    current_transition,
    ecmp_waypoints,
    waypoint_time,
    waypoint_times,
)

JUMP_TOL = 2e-4  # [m] largest accepted DCM reference jump at a preview-window shift


@pytest.fixture(scope="module")
def plan():
    return straight_walk(num_steps=9, step_length=0.3, step_time=0.8, double_support_time=0.2)


def test_waypoints_heel_to_toe_and_midpoints(plan):
    """Waypoints: initial midpoint, heel/toe along each foot's x axis, final midpoint."""
    W = ecmp_waypoints(plan, plan.footholds, -0.03, 0.05)
    F = plan.footholds
    assert W.shape == (2 * plan.num_steps, 3)
    np.testing.assert_allclose(W[0], 0.5 * (F[0] + F[1]))
    np.testing.assert_allclose(W[4], F[2] + [-0.03, 0, 0])
    np.testing.assert_allclose(W[5], F[2] + [0.05, 0, 0])
    np.testing.assert_allclose(W[-1], 0.5 * (F[-1] + F[-2]))
    times = waypoint_times(plan)
    assert times[4] == pytest.approx(plan.step_start(2) + 0.2)
    assert times[5] == pytest.approx(plan.step_start(3))
    assert [waypoint_time(plan, g) for g in range(len(times))] == pytest.approx(times)


def test_reference_continuous_across_steps_and_preview_shift(plan):
    """ξ_ref, r_vrp,ref jump by less than JUMP_TOL at step boundaries (window shift) and
    not at all at the double → single support switch inside a step."""
    planner = WalkingDcmPlanner(WalkingPlanParams(preview_steps=3))
    F = plan.footholds
    for k in range(1, plan.num_steps):
        for t in (plan.step_start(k), plan.step_start(k) + plan.double_support_time):
            a = planner.reference(plan, t - 1e-9, F)
            b = planner.reference(plan, t + 1e-9, F)
            assert np.linalg.norm(a.dcm - b.dcm) < JUMP_TOL
            assert np.linalg.norm(a.vrp - b.vrp) < 1e-6


def test_sampled_reference_obeys_dcm_dynamics(plan):
    """Central differences of the replanned ξ_ref(t) equal (ξ_ref - r_vrp,ref)/b (5.39)
    away from the window shifts, to 1e-4 m/s."""
    planner = WalkingDcmPlanner()
    h, b = 1e-4, planner.b
    rng = np.random.default_rng(3)
    for t in rng.uniform(0.0, plan.end_time, 60):
        if min(abs(t - plan.step_start(k)) for k in range(plan.num_steps + 1)) < 2 * h:
            continue
        r = planner.reference(plan, t, plan.footholds)
        fd = (planner.reference(plan, t + h, plan.footholds).dcm
              - planner.reference(plan, t - h, plan.footholds).dcm) / (2 * h)
        np.testing.assert_allclose(fd, (r.dcm - r.vrp) / b, atol=1e-4)
        np.testing.assert_allclose(r.dcm_rate, (r.dcm - r.vrp) / b, atol=1e-12)


def test_ecmp_reference_inside_support_polygon():
    """On a curved walk the eCMP reference stays inside the stance sole in single support
    and inside the convex hull of both soles in double support (margin 1 mm)."""
    cfg = load_robot_config("loco_humanoid")
    corners = (cfg.sole_corners_array - cfg.sole_center)[:, :2]
    plan = curved_walk(num_steps=10, step_length=0.25, radius=1.2)
    planner = WalkingDcmPlanner()
    shrink = 1.0 - 0.001 / 0.05
    hulls = {}
    for t in np.linspace(0.0, plan.end_time + 0.5, 400):
        g = gait_phase(plan, t)
        k = g.step_index
        feet = (k,) if g.phase == "single" else ((0, 1) if k == 0 else (k - 1, k))
        if feet not in hulls:
            pts = []
            for j in feet:
                c, s = math.cos(plan.yaws[j]), math.sin(plan.yaws[j])
                R = np.array([[c, -s], [s, c]])
                pts.append(plan.footholds[j, :2] + shrink * corners @ R.T)
            hulls[feet] = ConvexHull(np.vstack(pts)).equations
        hull = hulls[feet]
        r = planner.reference(plan, t, plan.footholds).ecmp
        assert np.all(hull[:, :2] @ r[:2] + hull[:, 2] <= 0.0), (t, g.phase, r)
        assert r[2] == pytest.approx(0.0)


def test_step_adjustment_cancels_dcm_error(plan):
    """After the adjustment the replanned ξ_ini of the first affected transition equals the
    previewed DCM ξ_ref,ini,FA + (ξ - ξ_ref) (5.66), horizontally to 1e-9 m."""
    params = WalkingPlanParams(limits=FootstepLimits(5.0, 0.0, 5.0))
    planner = WalkingDcmPlanner(params)
    k = 3
    t = plan.step_start(k) + 0.45  # single support of step 3
    nominal = planner.reference(plan, t, plan.footholds)
    error = np.array([0.04, -0.03, 0.0])
    adjusted = planner.update(plan, t, plan.footholds, nominal.dcm + error)
    assert np.linalg.norm(adjusted.adjustment) > 0.01
    np.testing.assert_allclose(adjusted.footholds[: k + 1], plan.footholds[: k + 1])
    np.testing.assert_allclose(adjusted.footholds[k + 2:], plan.footholds[k + 2:])
    replanned = planner.reference(plan, t, adjusted.footholds)
    first = current_transition(plan, t)
    mask = np.zeros(replanned.plan.ecmp_waypoints.shape[0], bool)
    mask[2 * k + 2 - first: 2 * k + 4 - first] = True
    fa = first_affected_transition(mask)
    np.testing.assert_allclose(replanned.plan.xi_ini[fa, :2],
                               nominal.plan.xi_ini[fa, :2] + error[:2], atol=1e-9)
    np.testing.assert_allclose(replanned.dcm, adjusted.dcm, atol=1e-12)


def test_adjustment_of_the_final_foothold_cancels_the_error(plan):
    """In the last swing the final midpoints move by half the foot shift and still cancel."""
    planner = WalkingDcmPlanner(WalkingPlanParams(limits=FootstepLimits(5.0, 0.0, 5.0)))
    k = plan.num_steps - 2
    t = plan.step_start(k) + 0.4
    nominal = planner.reference(plan, t, plan.footholds)
    error = np.array([0.02, 0.01, 0.0])
    adjusted = planner.update(plan, t, plan.footholds, nominal.dcm + error)
    replanned = planner.reference(plan, t, adjusted.footholds)
    fa = 2 * k + 1 - current_transition(plan, t)
    np.testing.assert_allclose(replanned.plan.xi_ini[fa, :2],
                               nominal.plan.xi_ini[fa, :2] + error[:2], atol=1e-9)


def test_clamp_keeps_minimum_width_and_reach(plan):
    """A large DCM error towards the stance foot's side cannot make the swing foot cross;
    a large forward error is limited to max_step_length."""
    limits = FootstepLimits(max_step_length=0.6, min_step_width=0.12, max_step_width=0.4)
    planner = WalkingDcmPlanner(WalkingPlanParams(limits=limits))
    k = 2  # stance left foot 2, the right foot swings to foothold 3
    t = plan.step_start(k) + 0.4
    nominal = planner.reference(plan, t, plan.footholds)
    inward = planner.update(plan, t, plan.footholds, nominal.dcm + [0.0, 0.5, 0.0])
    lateral = inward.footholds[k + 1, 1] - plan.footholds[k, 1]
    assert plan.sides[k] == LEFT and lateral == pytest.approx(-0.12)
    forward = planner.update(plan, t, plan.footholds, nominal.dcm + [1.0, 0.0, 0.0])
    d = forward.footholds[k + 1] - plan.footholds[k]
    assert np.linalg.norm(d) == pytest.approx(0.6)


def test_adjusted_foothold_frozen_at_touchdown_and_off_switch(plan):
    """The foothold adjusted before touch-down is kept afterwards (executed) even with a new
    DCM error; with step_adjustment=False nothing moves."""
    planner = WalkingDcmPlanner()
    k = 3
    t = plan.step_start(k) + 0.4
    ref = planner.reference(plan, t, plan.footholds)
    first = planner.update(plan, t, plan.footholds, ref.dcm + [0.03, 0.0, 0.0])
    late = planner.update(plan, plan.step_start(k + 1) - 0.01, first.footholds,
                          ref.dcm + [0.2, 0.0, 0.0])
    np.testing.assert_allclose(late.footholds[k + 1], first.footholds[k + 1])
    after = planner.update(plan, plan.step_start(k + 1) + 0.05, late.footholds,
                           ref.dcm - [0.3, 0.0, 0.0])
    np.testing.assert_allclose(after.footholds[k + 1], first.footholds[k + 1])
    off = WalkingDcmPlanner(WalkingPlanParams(step_adjustment=False))
    still = off.update(plan, t, plan.footholds, ref.dcm + [0.1, 0.1, 0.0])
    np.testing.assert_allclose(still.footholds, plan.footholds)


def test_adjusted_height_follows_the_ground(plan):
    """An adjusted foothold takes its z from the ground height function."""
    planner = WalkingDcmPlanner(ground_height=lambda x, y: 0.1 * x)
    t = plan.step_start(2) + 0.4
    ref = planner.reference(plan, t, plan.footholds)
    out = planner.update(plan, t, plan.footholds, ref.dcm + [0.05, 0.0, 0.0])
    assert out.footholds[3, 2] == pytest.approx(0.1 * out.footholds[3, 0])


def test_params_validation():
    """Bad parameters raise ConfigError naming the field."""
    with pytest.raises(ConfigError, match="preview_steps=2"):
        WalkingPlanParams(preview_steps=2)
    with pytest.raises(ConfigError, match="heel_offset=0.1"):
        WalkingPlanParams(heel_offset=0.1, toe_offset=0.05)
    with pytest.raises(ConfigError, match="footholds has shape"):
        WalkingDcmPlanner().reference(
            straight_walk(num_steps=5), 0.0, np.zeros((3, 3)))


def _push_recovery(step_adjustment: bool) -> tuple[float, float]:
    """Point mass under the DCM law (5.63), 0.4 m/s push to the swing side 0.2 s before touch-down.

    Returns the largest horizontal distance of the commanded eCMP from its reference and
    the final DCM error [m].
    """
    from loco_drake.walking.tracking import desired_external_force, ecmp_from_force

    m, g, k_xi, dt = 60.0, 9.81, 3.0, 0.005
    plan = straight_walk(num_steps=7, step_length=0.3, step_time=0.8, double_support_time=0.2)
    planner = WalkingDcmPlanner(WalkingPlanParams(step_adjustment=step_adjustment, k_xi=k_xi))
    b = planner.b
    x, xd = planner.reference(plan, 0.0, plan.footholds).dcm.copy(), np.zeros(3)
    footholds, deviation = np.zeros((0, 3)), 0.0
    t_push = plan.step_start(4) - 0.2  # late in the swing of the left foot (step 3)
    for i in range(int((plan.end_time + 1.0) / dt)):
        t = i * dt
        if abs(t - t_push) < 0.5 * dt:
            xd = xd + [0.0, 0.4, 0.0]
        xi = x + b * xd
        ref = planner.update(plan, t, footholds, xi)
        footholds = ref.footholds
        f = desired_external_force(x, xi, ref.dcm, ref.vrp, b, k_xi, m, g)
        deviation = max(deviation, float(np.linalg.norm((ecmp_from_force(x, f, b, m)
                                                         - ref.ecmp)[:2])))
        xdd = f / m + [0.0, 0.0, -g]
        x, xd = x + dt * xd + 0.5 * dt * dt * xdd, xd + dt * xdd
    return deviation, float(np.linalg.norm(x + b * xd - ref.dcm))


def test_step_adjustment_keeps_the_commanded_ecmp_nearer_its_reference():
    """Closed loop (point mass, lateral push): with step adjustment the commanded eCMP
    deviates at most 0.7× as far from its reference as without; both recover (< 1 mm)."""
    without, end_without = _push_recovery(False)
    with_adjustment, end_with = _push_recovery(True)
    assert with_adjustment < 0.7 * without
    assert end_without < 1e-3 and end_with < 1e-3


def test_adjusted_replan_equals_a_full_replan_exactly():
    """The partial replan after moving foothold k+1 (every swing of the walk, the last ones
    included) gives bit for bit the plan of a full replan over the moved footholds."""
    plan = straight_walk(num_steps=7, step_length=0.25, step_time=0.7,
                         double_support_time=0.2)
    planner = WalkingDcmPlanner(WalkingPlanParams(dz_vrp=0.8, stance_offset=0.02))
    for k in range(1, plan.num_steps - 1):
        t = plan.step_start(k) + plan.double_support_time + 0.1
        _, first, last = planner._window(plan, t)
        F = np.array(plan.footholds)
        nominal = planner._plan(plan, F, first, last)
        F[k + 1] += [0.03, -0.02, 0.01]
        full = planner._plan(plan, F, first, last)
        partial = planner._adjusted_plan(plan, F, k, first, last, nominal)
        for name in ("ecmp_waypoints", "xi_ini", "xi_end", "vrp_waypoints", "times"):
            np.testing.assert_array_equal(getattr(partial, name), getattr(full, name))
