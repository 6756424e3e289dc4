"""Point-foot DCM walking kernel (thesis §5.4.1)."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from loco_drake.walking.dcm_plan import plan_dcm
from loco_drake.walking.footsteps import FootstepPlan, straight_footholds
from loco_drake.walking.pointfoot_walking import (
    PointFootWalkingController,
    PointFootWalkingParams,
    constant_vrp_dcm_ends,
    predict_transition_state,
)

RNG = np.random.default_rng(7)


def test_constant_vrp_ends_match_closed_form_planner():
    """The constant-VRP backward iteration equals plan_dcm over constant-eCMP phases."""
    b, T, dz = np.sqrt(0.8 / 9.81), 0.5, 0.8
    ecmps = RNG.normal(size=(5, 3))
    waypoints = np.repeat(ecmps, 2, axis=0)  # constant phase, then a quick transition
    durations = np.tile([T, 1e-3], 5)[:-1]
    plan = plan_dcm(waypoints, durations, dz)
    # Shorten the quick transitions to zero by comparing with a plan of constant phases only.
    vrps = ecmps + [0, 0, dz]
    ends = constant_vrp_dcm_ends(vrps, T, b)
    assert np.allclose(ends[-1], vrps[-1])
    for j in range(4):  # end of constant phase j is close to the start of the next one
        np.testing.assert_allclose(ends[j], plan.xi_ini[2 * j + 2], atol=5e-3)


def test_constant_vrp_dcm_satisfies_dcm_ode():
    """ξ(t) = v + e^{(t−T)/b}(ξ_end − v) ends at ξ_end and starts at the next step's end."""
    b, T = 0.3, 0.5
    vrps = RNG.normal(size=(4, 3))
    ends = constant_vrp_dcm_ends(vrps, T, b)
    for j in range(1, 4):
        xi_ini = vrps[j] + np.exp(-T / b) * (ends[j] - vrps[j])
        np.testing.assert_allclose(xi_ini, ends[j - 1], atol=1e-12)


def test_transition_prediction_matches_integration():
    """The analytic CoM prediction equals integrating ẋ = (ξ − x)/b with ξ = ξ_ref + Δξ."""
    b, T, tau = 0.28, 0.5, 0.13
    vrp, dcm_end = RNG.normal(size=3), RNG.normal(size=3)
    dcm_error, x0 = 0.1 * RNG.normal(size=3), RNG.normal(size=3)

    def rhs(s, x):
        xi = vrp + np.exp((s - T) / b) * (dcm_end - vrp) + dcm_error
        return (xi - x) / b

    sol = solve_ivp(rhs, (tau, T), x0, rtol=1e-11, atol=1e-12)
    x_end, xi_end = predict_transition_state(x0, dcm_error, vrp, dcm_end, tau, T, b)
    np.testing.assert_allclose(x_end, sol.y[:, -1], atol=1e-8)
    np.testing.assert_allclose(xi_end, dcm_end + dcm_error, atol=1e-12)


def _controller(step_adjustment=True):
    params = PointFootWalkingParams(step_adjustment=step_adjustment)
    footholds, sides = straight_footholds(8, 0.3, 0.2)
    return PointFootWalkingController(params, lambda x, y: np.zeros_like(x)), \
        FootstepPlan(footholds, sides, 0.5)


def test_on_reference_the_leg_force_points_along_the_leg_and_no_step_moves():
    """Started on the DCM reference, the desired eCMP is the foot and footholds stay put."""
    ctrl, plan = _controller()
    footholds = np.array(plan.footholds)
    xi_ref = ctrl.reference(plan, 0.0, footholds)[5]
    out = ctrl.control(plan, 0.0, xi_ref, np.zeros(3), footholds)
    np.testing.assert_allclose(out.ecmp_desired, plan.footholds[0], atol=1e-9)
    np.testing.assert_allclose(out.ecmp_feasible, plan.footholds[0], atol=1e-9)
    np.testing.assert_allclose(footholds, plan.footholds, atol=1e-9)
    leg = xi_ref - plan.footholds[0]
    assert np.linalg.norm(np.cross(out.leg_force, leg)) < 1e-6 * np.linalg.norm(out.leg_force)


def test_lateral_dcm_error_moves_the_next_step_outward():
    """A DCM error to the left shifts the adjusted next foothold to the left."""
    ctrl, plan = _controller()
    footholds = np.array(plan.footholds)
    x = ctrl.reference(plan, 0.2, footholds)[5]
    out = ctrl.control(plan, 0.2, x, np.array([0.0, 0.3, 0.0]), footholds)
    assert out.next_foothold[1] > plan.footholds[1, 1] + 0.02
    assert footholds[1, 2] == pytest.approx(0.0, abs=1e-6)  # on the ground


def test_pulling_force_gives_free_fall():
    """A desired eCMP above the CoM (a pull) is projected onto the CoM: zero leg force."""
    ctrl, plan = _controller(step_adjustment=False)
    footholds = np.array(plan.footholds)
    x = ctrl.reference(plan, 0.0, footholds)[5]
    out = ctrl.control(plan, 0.0, x, np.array([0.0, 0.0, 6.0]), footholds)
    np.testing.assert_allclose(out.leg_force, 0.0, atol=1e-9)
