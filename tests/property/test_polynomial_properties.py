"""Property-based tests of the boundary-value polynomials (3.1)–(3.4) and the quintic blend
(5.34) on random valid and invalid inputs."""

import math

import numpy as np
from hypothesis import event, given
from hypothesis import strategies as st
from property_helpers import (
    BAD_SCALARS,
    NON_FINITE,
    PROPERTY,
    assert_config_error,
    bad_arrays,
    finite,
)

from loco_drake.errors import ConfigError
from loco_drake.tools.polynomials import (
    Polynomial,
    condition_matrix,
    polyval,
    quintic_blend,
    quintic_blend_time,
    solve_polynomial,
    time_row,
)

BAD_ORDERS = st.sampled_from([-1, -5, 2.5, 3.0, None, "3", True, math.nan])


def finite_array(value, ndims=(1,)) -> bool:
    """Whether ``value`` converts to a finite float array with ``ndim`` in ``ndims``."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return False
    return arr.ndim in ndims and arr.size > 0 and bool(np.isfinite(arr).all())


@st.composite
def boundary_problems(draw):
    """Conditions ``(t, d, value)`` of a well-posed problem: derivatives 0…k at both ends of
    ``[0, T]`` plus some interior positions, with scalar or vector values."""
    k = draw(st.integers(0, 2))
    interior = draw(st.integers(0, 2))
    duration = draw(finite(0.2, 3.0))
    dim = draw(st.sampled_from([None, 1, 2, 3]))

    def value():
        if dim is None:
            return draw(finite(-5.0, 5.0))
        return np.array(draw(st.lists(finite(-5.0, 5.0), min_size=dim, max_size=dim)))

    times = [0.0] * (k + 1) + [duration] * (k + 1)
    derivatives = list(range(k + 1)) * 2
    fractions = draw(st.lists(st.sampled_from([0.2, 0.35, 0.5, 0.65, 0.8]), unique=True,
                              min_size=interior, max_size=interior))
    times += [f * duration for f in fractions]
    derivatives += [0] * interior
    conditions = [(t, d, value()) for t, d in zip(times, derivatives)]
    return conditions, len(conditions) - 1


@PROPERTY
@given(boundary_problems())
def test_solution_meets_every_boundary_condition(problem):
    """The solved polynomial takes every prescribed value and derivative at its time
    (scalar or vector values), through polyval and the Polynomial class alike."""
    conditions, order = problem
    try:
        coeffs = solve_polynomial(conditions, order)
    except ConfigError as exc:  # close interior points can be rejected, never accepted wrongly
        assert "ill-conditioned" in str(exc)
        event("rejected as ill-conditioned")
        return
    poly = Polynomial(coeffs)
    assert poly.order == order
    scale = 1.0 + max(np.abs(v).max() for _, _, v in conditions)
    for t, d, v in conditions:
        np.testing.assert_allclose(polyval(coeffs, t, d), v, atol=1e-7 * scale)
        np.testing.assert_allclose(poly(t, d), v, atol=1e-7 * scale)


@PROPERTY
@given(st.integers(0, 7), st.integers(0, 8), finite(-3.0, 3.0),
       st.lists(finite(-3.0, 3.0), min_size=1, max_size=5))
def test_time_rows_and_condition_matrix_agree_with_polyval(order, derivative, t, times):
    """time_row(t, n, d)[i] is the d-th derivative of tⁱ (polyval of the unit vector eᵢ),
    and condition_matrix stacks those rows; derivatives above the order vanish."""
    row = time_row(t, order, derivative)
    assert row.shape == (order + 1,)
    for i in range(order + 1):
        unit = np.eye(order + 1)[i]
        assert row[i] == polyval(unit, t, derivative)
        expected = math.perm(i, derivative) * t ** (i - derivative) if i >= derivative else 0.0
        assert math.isclose(row[i], expected, rel_tol=1e-12, abs_tol=1e-12)
    ds = [derivative] * len(times)
    matrix = condition_matrix(times, ds, order)
    for r, ti in zip(matrix, times):
        np.testing.assert_array_equal(r, time_row(ti, order, derivative))


@PROPERTY
@given(st.lists(finite(-3.0, 3.0), min_size=1, max_size=8), finite(-2.0, 2.0))
def test_polyval_derivative_is_the_slope(coeffs, t):
    """polyval(p, t, 1) matches the central finite difference of polyval(p, t)."""
    h = 1e-6
    slope = (polyval(coeffs, t + h) - polyval(coeffs, t - h)) / (2 * h)
    scale = 1.0 + sum(abs(c) * 3.0**i for i, c in enumerate(coeffs))
    assert abs(polyval(coeffs, t, 1) - slope) < 1e-6 * scale


@PROPERTY
@given(finite(0.0, 1.0), finite(0.05, 5.0), st.integers(0, 4))
def test_quintic_blend_boundaries_and_shape(tau, duration, derivative):
    """φ(0) = 0, φ(1) = 1 with vanishing first and second derivatives at both ends; φ
    rises monotonically within [0, 1] and is point-symmetric, φ(1-τ) = 1-φ(τ); the timed
    blend scales the k-th derivative by T^-k."""
    assert quintic_blend(0.0) == 0.0 and quintic_blend(1.0) == 1.0
    for end in (0.0, 1.0):
        assert abs(quintic_blend(end, 1)) < 1e-12 and abs(quintic_blend(end, 2)) < 1e-12
    phi = quintic_blend(tau)
    assert -1e-15 <= phi <= 1.0 + 1e-15 and quintic_blend(tau, 1) >= -1e-12
    assert abs(quintic_blend(1.0 - tau) - (1.0 - phi)) < 1e-12
    t = tau * duration
    expected = quintic_blend(t / duration, derivative) / duration**derivative
    assert math.isclose(quintic_blend_time(t, duration, derivative), expected,
                        rel_tol=1e-12, abs_tol=1e-12)


# ------------------------------------------------------------------------ invalid inputs


@PROPERTY
@given(st.data())
def test_invalid_time_rows_raise_config_error(data):
    """time_row and condition_matrix reject NaN/inf or non-numeric times, negative or
    non-integer orders and derivatives, and derivatives that do not match the times."""
    field = data.draw(st.sampled_from(["t", "order", "derivative"]))
    args = {"t": 0.5, "order": 3, "derivative": 1}
    args[field] = data.draw(BAD_SCALARS if field == "t" else BAD_ORDERS)
    assert_config_error(time_row, field, **args)
    field = data.draw(st.sampled_from(["times", "derivatives", "order"]))
    args = {"times": [0.0, 0.5, 1.0], "derivatives": [0, 1, 2], "order": 3}
    args[field] = data.draw({
        "times": bad_arrays((3,)).filter(lambda v: not finite_array(v)),
        "derivatives": st.sampled_from([[0, -1, 2], [0, 1.5, 2], [0, 1], "abc", [None] * 3]),
        "order": BAD_ORDERS}[field])
    assert_config_error(condition_matrix, field, **args)


@PROPERTY
@given(boundary_problems(), st.data())
def test_invalid_conditions_raise_config_error(problem, data):
    """solve_polynomial rejects a wrong number of conditions, non-tuples, NaN/inf or
    non-numeric times and values, values of mixed shapes, bad derivatives, duplicated
    conditions (a singular system) and bad orders with a ConfigError naming the field."""
    conditions, order = problem
    case = data.draw(st.sampled_from(
        ["count", "not tuples", "nan time", "nan value", "bad value", "mixed shapes",
         "bad derivative", "duplicate", "not a list", "order"]))
    bad = list(conditions)
    field = "conditions"
    if case == "count":
        bad = bad[:-1]
    elif case == "not tuples":
        bad[0] = data.draw(st.sampled_from([0.5, None, "t"]))
    elif case == "nan time":
        bad[-1] = (data.draw(NON_FINITE), 0, bad[-1][2])
    elif case == "nan value":
        bad[0] = (bad[0][0], bad[0][1], np.full(np.shape(bad[0][2]), data.draw(NON_FINITE)))
    elif case == "bad value":
        bad[0] = (bad[0][0], bad[0][1], data.draw(st.sampled_from(["x", None, {}])))
    elif case == "mixed shapes":
        bad[0] = (bad[0][0], bad[0][1], np.append(np.atleast_1d(bad[0][2]), 1.0))
    elif case == "bad derivative":
        bad[0] = (bad[0][0], data.draw(st.sampled_from([-1, 1.0, None, "0"])), bad[0][2])
        field = "derivative"
    elif case == "duplicate":
        bad[1] = bad[0]
    elif case == "not a list":
        bad = data.draw(st.sampled_from([None, 3, object()]))
    else:
        order = data.draw(BAD_ORDERS)
        field = "order"
    assert_config_error(solve_polynomial, field, bad, order)


@PROPERTY
@given(st.lists(finite(-3.0, 3.0), min_size=1, max_size=6), st.data())
def test_invalid_evaluation_raises_config_error(coeffs, data):
    """polyval, Polynomial and the quintic blends reject NaN/inf or non-numeric
    coefficients and times, misshaped coefficients, bad derivatives and non-positive
    durations with a ConfigError naming the field (never return NaN)."""
    field = data.draw(st.sampled_from(["coeffs", "t", "derivative"]))
    args = {"coeffs": coeffs, "t": 0.5, "derivative": 0}
    if field == "coeffs":
        args[field] = data.draw(st.one_of(
            bad_arrays((len(coeffs),)).filter(lambda c: not finite_array(c, (1, 2))),
            st.just(np.ones((2, 2, 2))), st.just([])))
    elif field == "t":
        args[field] = data.draw(st.sampled_from([math.nan, None, "abc", object(), [[0.1, "x"]]]))
    else:
        args[field] = data.draw(BAD_ORDERS)
    assert_config_error(polyval, field, **args)
    if field == "coeffs":
        assert_config_error(Polynomial, "coeffs", args[field])
    assert_config_error(polyval, "t", [0.0, 1.0], [0.0, math.inf], 0)  # overflow to inf
    tau_args = {"tau": args["t"], "derivative": args["derivative"]}
    if field in ("t", "derivative"):
        name = "tau" if field == "t" else "derivative"
        assert_config_error(quintic_blend, name, **tau_args)
        assert_config_error(quintic_blend_time, field, args["t"], 1.0, args["derivative"])
    assert_config_error(quintic_blend_time, "duration", 0.5,
                        data.draw(st.one_of(BAD_SCALARS, finite(-3.0, 0.0))))
