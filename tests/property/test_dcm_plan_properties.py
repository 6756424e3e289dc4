"""Property-based tests of the closed-form DCM planner (5.34)–(5.45) and its step-adjustment
gains (5.64)–(5.67) on random valid and invalid inputs."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from property_helpers import (
    BAD_SCALARS,
    PROPERTY,
    assert_config_error,
    bad_arrays,
    finite,
    vectors,
)

from loco_drake.walking.dcm_plan import (
    DcmPlanner,
    first_affected_transition,
    plan_dcm,
    step_adjustment_gains,
    step_adjustment_offset,
)


@st.composite
def plan_inputs(draw, max_waypoints: int = 8):
    """Random eCMP waypoints (N, 3) [m] with some constant phases (repeated waypoints),
    durations (N-1,) [s], dz_vrp [m] and g [m/s²]."""
    n = draw(st.integers(2, max_waypoints))
    waypoints = [draw(vectors(3, -1.0, 1.0))]
    for _ in range(n - 1):
        repeat = draw(st.booleans())
        waypoints.append(waypoints[-1].copy() if repeat else draw(vectors(3, -1.0, 1.0)))
    durations = draw(st.lists(finite(0.02, 1.5), min_size=n - 1, max_size=n - 1))
    return np.array(waypoints), np.array(durations), draw(finite(0.3, 1.2)), draw(finite(5.0, 15.0))


def interior_times(plan, fractions):
    """Times inside the transitions (never on a boundary), one per (transition, fraction)."""
    return [plan.times[i] + f * plan.durations[i]
            for i in range(plan.num_transitions) for f in fractions]


@PROPERTY
@given(plan_inputs())
def test_dcm_ends_on_the_final_vrp(case):
    """The terminal constraint holds: ξ at (and after) the end is the last VRP waypoint
    r_ecmp,N-1 + Δz ẑ, at rest; before the start the plan holds its initial DCM."""
    W, T, dz, g = case
    plan = plan_dcm(W, T, dz, g)
    final = W[-1] + [0.0, 0.0, dz]
    np.testing.assert_array_equal(plan.xi_end[-1], final)
    np.testing.assert_array_equal(plan.vrp_waypoints, W + [0.0, 0.0, dz])
    assert plan.b == math.sqrt(dz / g)
    assert plan.duration == plan.times[-1] and plan.times[0] == 0.0
    np.testing.assert_allclose(np.diff(plan.times), T, rtol=1e-12, atol=1e-15)
    for t in (plan.duration, plan.duration + 1.0, math.inf):
        xi, xid, vrp = plan.sample(t)
        np.testing.assert_allclose(xi, final, atol=1e-12)
        np.testing.assert_allclose(vrp, final, atol=1e-12)
        np.testing.assert_allclose(xid, 0.0, atol=1e-9)
    for t in (0.0, -1.0, -math.inf):
        np.testing.assert_allclose(plan.dcm(t), plan.xi_ini[0], atol=1e-12)


@PROPERTY
@given(plan_inputs())
def test_dcm_and_vrp_are_continuous_at_transitions(case):
    """ξ is continuous between transitions: ξ_end,i = ξ_ini,i+1, and ξ (and the VRP)
    evaluated just before and at each boundary agree; the VRP passes its waypoints."""
    W, T, dz, g = case
    plan = plan_dcm(W, T, dz, g)
    np.testing.assert_array_equal(plan.xi_end[:-1], plan.xi_ini[1:])
    scale = 1.0 + np.abs(W).max()
    for i in range(1, plan.num_transitions):
        t = plan.times[i]
        before = math.nextafter(t, -math.inf)
        np.testing.assert_allclose(plan.dcm(before), plan.dcm(t), atol=1e-9 * scale)
        np.testing.assert_allclose(plan.dcm(t), plan.xi_ini[i], atol=1e-9 * scale)
        np.testing.assert_allclose(plan.vrp(before), plan.vrp(t), atol=1e-9 * scale)
    for i, t in enumerate(plan.times):
        np.testing.assert_allclose(plan.vrp(t), plan.vrp_waypoints[i], atol=1e-12 * scale)
        np.testing.assert_allclose(plan.ecmp(t), W[i], atol=1e-12 * scale)


@PROPERTY
@given(plan_inputs(), st.lists(finite(0.05, 0.95), min_size=1, max_size=3))
def test_dcm_obeys_its_ode(case, fractions):
    """At sampled times ξ̇ = (ξ − r_vrp)/b (5.39, the 5.22-type ODE): the returned ξ̇ equals
    both that right-hand side and the central finite difference of ξ(t); the vectorised
    sampler returns the same numbers as the scalar one."""
    W, T, dz, g = case
    plan = plan_dcm(W, T, dz, g)
    ts = interior_times(plan, fractions)
    xis, xids, vrps = plan.sample_many(ts)
    for k, t in enumerate(ts):
        xi, xid, vrp = plan.sample(t)
        np.testing.assert_allclose(xid, (xi - vrp) / plan.b, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(xis[k], xi, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(xids[k], xid, rtol=1e-8, atol=1e-8)
        np.testing.assert_allclose(vrps[k], vrp, rtol=1e-12, atol=1e-12)
        i = plan.transition_index(t)
        h = 1e-5 * plan.durations[i]
        numeric = (plan.dcm(t + h) - plan.dcm(t - h)) / (2.0 * h)
        tol = 1e-4 * (1.0 + np.abs(xid).max())
        np.testing.assert_allclose(numeric, xid, atol=tol)


@PROPERTY
@given(plan_inputs(), vectors(3, -1.0, 1.0))
def test_plan_is_translation_equivariant_and_replan_matches(case, shift):
    """Shifting every waypoint by d shifts ξ by d (the plan is affine in the waypoints);
    DcmPlanner.plan equals plan_dcm, and replan over moved waypoints equals a fresh plan
    number for number."""
    W, T, dz, g = case
    plan = plan_dcm(W, T, dz, g)
    moved = plan_dcm(W + shift, T, dz, g)
    scale = 1.0 + np.abs(W).max() + np.abs(shift).max()
    np.testing.assert_allclose(moved.xi_ini, plan.xi_ini + shift, atol=1e-12 * scale)
    planner = DcmPlanner(dz, g)
    again = planner.plan(W, T)
    np.testing.assert_array_equal(again.xi_ini, plan.xi_ini)
    start = len(W) // 2
    rows = W[start:] + shift
    replanned = planner.replan(again, start, rows)
    fresh = planner.plan(np.vstack([W[:start], rows]), T)
    np.testing.assert_array_equal(replanned.xi_ini, fresh.xi_ini)
    np.testing.assert_array_equal(replanned.xi_end, fresh.xi_end)


@PROPERTY
@given(plan_inputs(), st.data())
def test_step_adjustment_gains_are_the_exact_sensitivities(case, data):
    """α_i = ∂ξ_ini,i/∂Δr (5.65): moving the adjustable waypoints by Δr moves ξ_ini,i by
    α_i Δr; with every waypoint adjustable all gains are 1; the offset Δξ/α cancels Δξ."""
    W, T, dz, g = case
    n = len(W)
    mask = np.array(data.draw(st.lists(st.booleans(), min_size=n, max_size=n)))
    plan = plan_dcm(W, T, dz, g)
    np.testing.assert_allclose(step_adjustment_gains(plan, np.ones(n, bool)), 1.0, atol=1e-12)
    alpha = step_adjustment_gains(plan, mask)
    assert alpha.shape == (n - 1,)
    delta = np.array([0.1, -0.05, 0.02])
    shifted = plan_dcm(W + np.outer(mask, delta), T, dz, g)
    np.testing.assert_allclose(shifted.xi_ini - plan.xi_ini, np.outer(alpha, delta), atol=1e-12)
    if mask.any():
        first = first_affected_transition(mask)
        assert 0 <= first < n - 1
        if abs(alpha[first]) > 1e-3:
            error = np.array([0.03, -0.02, 0.0])
            offset = step_adjustment_offset(error, alpha[first])
            np.testing.assert_allclose(alpha[first] * offset, error, atol=1e-15)


# ------------------------------------------------------------------------ invalid inputs


@settings(PROPERTY, max_examples=80)
@given(plan_inputs(), st.data())
def test_invalid_plan_inputs_raise_config_error(case, data):
    """NaN/inf, wrong shapes, wrong types, too few waypoints and non-positive durations,
    VRP heights or gravities make plan_dcm (and DcmPlanner) raise ConfigError naming the
    field, never another exception type."""
    W, T, dz, g = case
    field = data.draw(st.sampled_from(["ecmp_waypoints", "durations", "dz_vrp", "g"]))
    args = {"ecmp_waypoints": W, "durations": T, "dz_vrp": dz, "g": g}
    if field == "ecmp_waypoints":
        args[field] = data.draw(st.one_of(bad_arrays(W.shape), st.just(W[:1])))
    elif field == "durations":
        args[field] = data.draw(st.one_of(
            bad_arrays(T.shape), st.just(-T), st.just(0.0 * T), st.just(T[:-1])))
    else:
        args[field] = data.draw(st.one_of(BAD_SCALARS, finite(-10.0, 0.0)))
    assert_config_error(plan_dcm, field, **args)
    if field in ("dz_vrp", "g"):
        assert_config_error(DcmPlanner, field, args["dz_vrp"], args["g"])
    else:
        planner = DcmPlanner(dz, g)
        assert_config_error(planner.plan, field, args["ecmp_waypoints"], args["durations"])


@PROPERTY
@given(plan_inputs(), st.sampled_from([math.nan, None, "abc", [0.1, 0.2]]))
def test_invalid_sample_time_raises_config_error(case, t):
    """A time that is NaN or not a number makes the plan queries raise ConfigError naming
    ``t`` (infinite times are valid: they clamp to the ends)."""
    W, T, dz, g = case
    plan = plan_dcm(W, T, dz, g)
    for query in (plan.sample, plan.sample_floats, plan.dcm, plan.vrp, plan.ecmp,
                  plan.ecmp_rate, plan.ecmp_acceleration, plan.transition_index):
        assert_config_error(query, "t", t)
    bad_times = [0.0, t] if t is not None and np.ndim(t) == 0 else [[0.0, t]]
    if not (isinstance(t, list)):
        assert_config_error(plan.sample_many, "ts", bad_times)


@PROPERTY
@given(plan_inputs(), st.data())
def test_invalid_step_adjustment_inputs_raise_config_error(case, data):
    """Bad masks, DCM errors and gains make the step-adjustment helpers raise ConfigError
    naming the field."""
    W, T, dz, g = case
    plan = plan_dcm(W, T, dz, g)
    n = len(W)
    bad_mask = data.draw(st.sampled_from([
        np.ones(n + 1, bool), np.ones(n, float), None, "abc", np.ones((n, 1), bool)]))
    assert_config_error(step_adjustment_gains, "adjustable", plan, bad_mask)
    assert_config_error(step_adjustment_gains, "plan", "not a plan", np.ones(n, bool))
    assert_config_error(first_affected_transition, "adjustable",
                        data.draw(st.sampled_from([np.zeros(n, bool), [], None, "abc",
                                                   np.ones((2, 2), bool)])))
    assert_config_error(step_adjustment_offset, "dcm_error", data.draw(bad_arrays((3,))), 0.5)
    assert_config_error(step_adjustment_offset, "alpha_first_affected", np.zeros(3),
                        data.draw(st.one_of(BAD_SCALARS, st.just(0.0))))
    assert_config_error(step_adjustment_offset, "min_alpha", np.zeros(3), 0.5,
                        data.draw(st.one_of(BAD_SCALARS, st.just(-1.0))))
