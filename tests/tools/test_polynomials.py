"""Tests of the boundary-value polynomial solver (3.1)-(3.4)."""

import time

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.tools.polynomials import (
    Polynomial,
    polyval,
    quintic_blend,
    quintic_blend_time,
    solve_polynomial,
    time_row,
)


def test_time_row_matches_explicit_derivatives():
    """time_row(t, n, d) equals the hand-written d-th derivative of [1, t, ..., t^n]."""
    t = 1.7
    np.testing.assert_allclose(time_row(t, 4), [1, t, t**2, t**3, t**4], rtol=1e-14)
    np.testing.assert_allclose(time_row(t, 4, 1), [0, 1, 2 * t, 3 * t**2, 4 * t**3], rtol=1e-14)
    np.testing.assert_allclose(time_row(t, 4, 2), [0, 0, 2, 6 * t, 12 * t**2], rtol=1e-14)
    np.testing.assert_allclose(time_row(0.0, 3, 3), [0, 0, 0, 6], rtol=1e-14)
    np.testing.assert_array_equal(time_row(t, 2, 5), np.zeros(3))


def test_solution_meets_every_condition_vector_valued():
    """A quintic with vector values (x, y, z) meets all 6 position/velocity/acceleration rows."""
    rng = np.random.default_rng(0)
    T = 0.8
    values = rng.normal(size=(6, 3))
    conds = [(0, 0, values[0]), (0, 1, values[1]), (0, 2, values[2]),
             (T, 0, values[3]), (T, 1, values[4]), (T, 2, values[5])]
    p = solve_polynomial(conds, 5)
    assert p.shape == (6, 3)
    for t, d, v in conds:
        np.testing.assert_allclose(polyval(p, t, d), v, atol=1e-11)


def test_scalar_values_give_1d_coefficients_and_vectorised_eval():
    """Scalar values give (n+1,) coefficients; polyval over an array of times equals pointwise."""
    p = solve_polynomial([(0, 0, 1.0), (2, 0, 3.0), (2, 1, 0.5)], 2)
    assert p.shape == (3,)
    ts = np.linspace(-1, 3, 7)
    vec = polyval(p, ts, 1)
    np.testing.assert_allclose(vec, [polyval(p, t, 1) for t in ts], rtol=1e-14)
    assert isinstance(polyval(p, 0.5), float)
    pv = np.stack([p, 2 * p], axis=1)
    assert polyval(pv, ts).shape == (7, 2)


def test_derivative_is_consistent_with_finite_differences():
    """polyval(.., d=1) and d=2 match central differences of d=0 on a random polynomial."""
    rng = np.random.default_rng(1)
    poly = Polynomial(rng.normal(size=(7, 2)))
    t, h = 0.37, 1e-5
    fd1 = (poly(t + h) - poly(t - h)) / (2 * h)
    fd2 = (poly(t + h) - 2 * poly(t) + poly(t - h)) / h**2
    np.testing.assert_allclose(poly(t, 1), fd1, atol=1e-8)
    np.testing.assert_allclose(poly(t, 2), fd2, atol=1e-4)


def test_time_unit_does_not_matter_but_offsets_are_rejected():
    """Column scaling accepts any time unit (segment of 1e-3 s or 1e3 s) to 1e-9 relative error;
    a 0.5 s segment at t = 100 s (monomial basis ill-conditioned) raises ConfigError."""
    for T in (1e-3, 1e3):
        conds = [(0.0, 0, 1.0), (0.0, 1, 0.0), (0.0, 2, 0.0),
                 (T, 0, 2.0), (T, 1, 0.0), (T, 2, 0.0)]
        p = solve_polynomial(conds, 5)
        for t, d, v in conds:
            assert abs(polyval(p, t, d) - v) * T**d < 1e-9
        assert abs(polyval(p, T / 2) - 1.5) < 1e-9
    offset = [(100.0, 0, 1.0), (100.0, 1, 0.0), (100.0, 2, 0.0),
              (100.5, 0, 2.0), (100.5, 1, 0.0), (100.5, 2, 0.0)]
    with pytest.raises(ConfigError, match="ill-conditioned"):
        solve_polynomial(offset, 5)


@pytest.mark.parametrize(
    "conds, order",
    [
        ([(0, 0, 1.0), (0, 0, 2.0)], 1),  # same condition twice: singular
        ([(0, 2, 1.0), (1, 2, 2.0)], 1),  # derivative beyond order: undetermined
        ([(0, 0, 1.0)], 1),  # too few conditions
        ([(0, 0, 1.0), (1, 0, 2.0), (2, 0, 3.0)], 1),  # too many conditions
        ([(0, 0, 1.0), (1e-9, 0, 2.0), (2e-9, 0, 1.0), (1, 0, 1.0)], 3),  # clustered
        ([(0, 0, [1.0, 2.0]), (1, 0, [1.0])], 1),  # mismatched value shapes
        ([(0, 0, np.nan), (1, 0, 1.0)], 1),  # non-finite value
        ([(0, -1, 1.0), (1, 0, 1.0)], 1),  # negative derivative
    ],
)
def test_ill_posed_problems_raise_config_error(conds, order):
    """Singular, ill-conditioned or mis-sized condition sets raise ConfigError."""
    with pytest.raises(ConfigError):
        solve_polynomial(conds, order)


def test_quintic_blend_boundary_values():
    """φ(0)=0, φ(1)=1, φ' and φ'' vanish at both ends; the time version scales by T^-k."""
    assert quintic_blend(0.0) == 0.0 and abs(quintic_blend(1.0) - 1.0) < 1e-15
    for d in (1, 2):
        assert abs(quintic_blend(0.0, d)) < 1e-15 and abs(quintic_blend(1.0, d)) < 1e-13
    assert abs(quintic_blend(0.5, 1) - 1.875) < 1e-14
    T = 0.4
    assert abs(quintic_blend_time(0.2, T, 1) - 1.875 / T) < 1e-12


def test_solve_is_fast():
    """A 6-condition vector solve averages under 500 µs (about 0.1 ms measured; a guard against
    slow paths such as an SVD per call, generous for loaded machines)."""
    conds = [(0, 0, np.zeros(3)), (0, 1, np.zeros(3)), (0, 2, np.zeros(3)),
             (0.7, 0, np.ones(3)), (0.7, 1, np.zeros(3)), (0.7, 2, np.zeros(3))]
    solve_polynomial(conds, 5)
    n = 2000
    start = time.perf_counter()
    for _ in range(n):
        solve_polynomial(conds, 5)
    per_call = (time.perf_counter() - start) / n
    assert per_call < 500e-6, per_call
