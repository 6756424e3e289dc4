"""Property-based tests of the point-foot step adjustment (§5.4.1, (5.87)) on random valid
and invalid inputs."""

import math

import numpy as np
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st
from property_helpers import (
    BAD_SCALARS,
    PROPERTY,
    assert_config_error,
    bad_arrays,
    finite,
    vectors,
)

from loco_drake.errors import InfeasibleError
from loco_drake.walking.step_adjustment import (
    adjust_waypoints,
    adjusted_foothold,
    ideal_constant_vrp,
    predict_state,
    project_ecmp_point_foot,
)

G = 9.81
B = st.builds(lambda dz: math.sqrt(dz / G), finite(0.4, 1.2))
COMS = st.tuples(finite(-1.0, 1.0), finite(-1.0, 1.0), finite(0.6, 1.2)).map(np.array)


def slope(a: float, c: float, h0: float):
    """Ground ``z = h0 + a x + c y`` (vectorised)."""
    return lambda x, y: h0 + a * np.asarray(x) + c * np.asarray(y)


@PROPERTY
@given(COMS, vectors(3, -0.5, 0.5), vectors(3, -1.5, 1.5))
def test_projection_is_on_the_leg_line_and_only_pushes(com, foot, desired):
    """The realisable eCMP lies on the CoM→foot line; it is the orthogonal projection when
    the leg pushes, and the CoM itself (zero force) when the desired force would pull."""
    assume(np.linalg.norm(foot - com) > 1e-3)
    r = project_ecmp_point_foot(com, foot, desired)
    axis = (foot - com) / np.linalg.norm(foot - com)
    np.testing.assert_allclose(np.cross(r - com, axis), 0.0, atol=1e-12)
    reach = axis @ (desired - com)
    if reach > 0.0:
        assert abs((desired - r) @ axis) < 1e-12
        assert (com - r) @ (com - foot) >= 0.0
    else:
        np.testing.assert_array_equal(r, com)


@PROPERTY
@given(COMS, vectors(3, -1.0, 1.0), vectors(3, -0.5, 0.5), B, finite(0.0, 0.6),
       finite(0.0, 0.6))
def test_prediction_is_a_flow(x, xd, ecmp, b, h1, h2):
    """predict_state returns ξ = x + b ẋ, is the identity for a zero horizon and composes:
    predicting h1 then h2 equals predicting h1 + h2."""
    x1, xd1, xi1 = predict_state(x, xd, ecmp, b, h1, G)
    np.testing.assert_allclose(xi1, x1 + b * xd1, atol=1e-12 * (1 + np.abs(xi1).max()))
    x0, xd0, _ = predict_state(x, xd, ecmp, b, 0.0, G)
    np.testing.assert_allclose(x0, x, atol=1e-15)
    np.testing.assert_allclose(xd0, xd, atol=1e-12)
    x2, xd2, _ = predict_state(x1, xd1, ecmp, b, h2, G)
    x12, xd12, _ = predict_state(x, xd, ecmp, b, h1 + h2, G)
    scale = 1.0 + np.abs(x12).max() + np.abs(xd12).max()
    np.testing.assert_allclose(x2, x12, atol=1e-9 * scale)
    np.testing.assert_allclose(xd2, xd12, atol=1e-9 * scale)


@PROPERTY
@given(COMS, vectors(3, -0.3, 0.3), vectors(3, -0.3, 0.3), finite(0.1, 1.0), B)
def test_ideal_vrp_carries_the_dcm_to_its_end(x, d_ini, d_end, step_time, b):
    """Holding the ideal constant VRP for step_time moves ξ_ini exactly onto ξ_end."""
    xi_ini, xi_end = x + d_ini, x + d_end
    vrp = ideal_constant_vrp(xi_ini, xi_end, step_time, b)
    xd = (xi_ini - x) / b
    _, _, xi = predict_state(x, xd, vrp - [0.0, 0.0, b * b * G], b, step_time, G)
    np.testing.assert_allclose(xi, xi_end, atol=1e-9)


@settings(PROPERTY, max_examples=50)
@given(COMS, vectors(3, -0.2, 0.4), vectors(3, -0.3, 0.6), finite(0.3, 0.8), B,
       finite(-0.3, 0.3), finite(-0.3, 0.3), finite(-0.1, 0.1))
def test_adjusted_foothold_is_on_the_ground_and_the_leg_line(x0, d_ini, d_end, step_time, b,
                                                              a, c, h0):
    """The adjusted point foot lies on the ground z = h(x, y), on the ray from the CoM
    through the ideal eCMP and within max_reach of the CoM, or the step is reported as
    infeasible (InfeasibleError), never anything else."""
    dz = b * b * G
    ground = slope(a, c, h0)
    assume(x0[2] - ground(x0[0], x0[1]) > 0.2)
    xi_ini, xi_end = x0 + d_ini, x0 + d_end
    try:
        foot = adjusted_foothold(x0, xi_ini, xi_end, step_time, b, dz, ground, max_reach=2.0)
    except InfeasibleError:
        event("infeasible")
        return
    event("foothold found")
    assert abs(foot[2] - ground(foot[0], foot[1])) < 1e-9
    ecmp = ideal_constant_vrp(xi_ini, xi_end, step_time, b) - [0.0, 0.0, dz]
    axis = (ecmp - x0) / np.linalg.norm(ecmp - x0)
    np.testing.assert_allclose(np.cross(foot - x0, axis), 0.0, atol=1e-6)
    assert (foot - x0) @ axis > 0.0
    assert np.linalg.norm(foot - x0) <= 2.0 + 1e-6


@PROPERTY
@given(st.integers(1, 8), st.data())
def test_adjust_waypoints_moves_only_the_masked_rows(n, data):
    """Masked waypoints move by Δr; the others and the input are unchanged."""
    W = np.array(data.draw(st.lists(vectors(3), min_size=n, max_size=n)))
    mask = np.array(data.draw(st.lists(st.booleans(), min_size=n, max_size=n)))
    delta = data.draw(vectors(3))
    before = W.copy()
    out = adjust_waypoints(W, mask, delta)
    np.testing.assert_allclose(out[mask], W[mask] + delta, atol=1e-15)
    np.testing.assert_array_equal(out[~mask], W[~mask])
    np.testing.assert_array_equal(W, before)


# ------------------------------------------------------------------------ invalid inputs


@PROPERTY
@given(COMS, vectors(3, -0.5, 0.5), vectors(3, -1.5, 1.5), st.data())
def test_invalid_projection_inputs_raise_config_error(com, foot, desired, data):
    """A NaN/inf, misshaped or non-numeric CoM, foot or desired eCMP makes the point-foot
    projection raise ConfigError naming it (never return NaN or raise another type)."""
    args = {"com": com, "foot": foot, "ecmp_desired": desired}
    field = data.draw(st.sampled_from(list(args)))
    args[field] = data.draw(bad_arrays((3,)))
    assert_config_error(project_ecmp_point_foot, field, **args)


@PROPERTY
@given(COMS, vectors(3, -1.0, 1.0), vectors(3, -0.5, 0.5), B, st.data())
def test_invalid_prediction_inputs_raise_config_error(x, xd, ecmp, b, data):
    """predict_state and ideal_constant_vrp reject NaN/inf or misshaped states, a
    non-positive time constant, gravity or step time and a negative or overflowing horizon
    with a ConfigError naming the field."""
    args = {"x": x, "xd": xd, "ecmp": ecmp, "b": b, "horizon": 0.3, "g": G}
    field = data.draw(st.sampled_from(list(args)))
    if field in ("x", "xd", "ecmp"):
        args[field] = data.draw(bad_arrays((3,)))
    elif field == "horizon":
        args[field] = data.draw(st.one_of(BAD_SCALARS, finite(-5.0, -1e-6), st.just(1e4)))
    else:
        args[field] = data.draw(st.one_of(BAD_SCALARS, finite(-5.0, 0.0)))
    assert_config_error(predict_state, field, **args)
    ideal = {"xi_ini": x, "xi_end": x + xd, "step_time": 0.5, "b": b}
    field = data.draw(st.sampled_from(list(ideal)))
    if field in ("xi_ini", "xi_end"):
        ideal[field] = data.draw(bad_arrays((3,)))
    else:
        ideal[field] = data.draw(st.one_of(BAD_SCALARS, finite(-5.0, 0.0)))
    assert_config_error(ideal_constant_vrp, field, **ideal)


@settings(PROPERTY, max_examples=80)
@given(COMS, st.data())
def test_invalid_foothold_inputs_raise_config_error(x0, data):
    """adjusted_foothold rejects every invalid argument (NaN/inf or misshaped vectors,
    non-positive times and lengths, a ground that is not callable or returns NaN or the
    wrong shape, non-integer or zero sample and iteration counts) with a ConfigError
    naming it."""
    args = {"x_ini_est": x0, "xi_ini_est": x0 + [0.1, 0.0, 0.0],
            "xi_end_ref": x0 + [0.3, 0.05, 0.0], "step_time": 0.5, "b": 0.28, "dz_vrp": 0.8,
            "ground_height_fn": slope(0.0, 0.0, 0.0), "max_reach": 2.0, "samples": 32,
            "tol": 1e-9, "max_iter": 60}
    field = data.draw(st.sampled_from(list(args)))
    if field in ("x_ini_est", "xi_ini_est", "xi_end_ref"):
        args[field] = data.draw(bad_arrays((3,)))
    elif field == "ground_height_fn":
        args[field] = data.draw(st.sampled_from([
            None, 0.0, "flat", lambda x, y: np.nan * np.asarray(x),
            lambda x, y: np.zeros(3), lambda x, y: "low"]))
    elif field in ("samples", "max_iter"):
        args[field] = data.draw(st.sampled_from([0, -4, 2.5, None, "32", math.nan, True]))
    elif field == "tol":
        args[field] = data.draw(st.one_of(BAD_SCALARS, finite(-1.0, -1e-12)))
    else:
        args[field] = data.draw(st.one_of(BAD_SCALARS, finite(-5.0, 0.0)))
    assert_config_error(adjusted_foothold, field, **args)


@PROPERTY
@given(st.integers(1, 6), st.data())
def test_invalid_waypoint_shifts_raise_config_error(n, data):
    """adjust_waypoints rejects NaN/misshaped waypoints or shifts and a non-bool or
    miscounted mask with a ConfigError naming the field."""
    args = {"waypoints": np.zeros((n, 3)), "adjustable": np.ones(n, bool),
            "delta": np.zeros(3)}
    field = data.draw(st.sampled_from(list(args)))
    args[field] = data.draw({
        "waypoints": bad_arrays((n, 3)).filter(  # (k, 3) waypoints are valid
            lambda w: not (isinstance(w, np.ndarray) and w.ndim == 2 and w.shape[1] == 3
                           and w.shape[0] != n)),
        "adjustable": st.sampled_from([None, "all", np.ones(n + 1, bool), np.ones(n)]),
        "delta": bad_arrays((3,))}[field])
    assert_config_error(adjust_waypoints, field, **args)
