"""Tests of the pseudoinverses and null spaces (3.45)-(3.55)."""

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.tools.pseudoinverse import (
    damped_least_squares,
    damped_pseudoinverse,
    independent_columns,
    left_pseudoinverse,
    null_space_projector,
    reduced_null_space,
    right_pseudoinverse,
)


def _spd(rng, k):
    a = rng.normal(size=(k, k))
    return a @ a.T + k * np.eye(k)


@pytest.mark.parametrize("m, n", [(8, 4), (4, 8), (5, 5)])
@pytest.mark.parametrize("kind", ["diag", "full"])
def test_damped_solution_is_the_stacked_least_squares_minimiser(m, n, kind):
    """(3.49) equals lstsq of the stack [W½ D; Λ½] u ≈ [W½ d; 0], the explicit minimiser of
    ‖Du - d‖²_W + ‖u‖²_Λ, to 1e-10, for over-, under- and fully determined D."""
    rng = np.random.default_rng(m * 10 + n)
    d_matrix = rng.normal(size=(m, n))
    d_des = rng.normal(size=m)
    if kind == "diag":
        w, lam = rng.uniform(0.5, 5.0, m), rng.uniform(0.01, 0.5, n)
        w_full, lam_full = np.diag(w), np.diag(lam)
    else:
        w = w_full = _spd(rng, m)
        lam = lam_full = 0.1 * _spd(rng, n)
    u = damped_least_squares(d_matrix, d_des, w, lam)
    w_half = np.linalg.cholesky(w_full).T  # W = w_halfᵀ w_half
    lam_half = np.linalg.cholesky(lam_full).T
    stack = np.vstack((w_half @ d_matrix, lam_half))
    rhs = np.concatenate((w_half @ d_des, np.zeros(n)))
    u_ref = np.linalg.lstsq(stack, rhs, rcond=None)[0]
    np.testing.assert_allclose(u, u_ref, atol=1e-10)
    grad = d_matrix.T @ w_full @ (d_matrix @ u - d_des) + lam_full @ u
    assert np.abs(grad).max() < 1e-10


def test_scalar_damping_and_default_weight():
    """Scalar Λ = λ I and W = None (identity) give (DᵀD + λI)⁻¹Dᵀ to 1e-12."""
    rng = np.random.default_rng(5)
    d_matrix = rng.normal(size=(3, 6))
    expected = np.linalg.solve(d_matrix.T @ d_matrix + 0.1 * np.eye(6), d_matrix.T)
    np.testing.assert_allclose(damped_pseudoinverse(d_matrix, damping=0.1), expected, atol=1e-12)


def test_left_pseudoinverse_over_determined():
    """For full column rank D (m > n): D#D = I and (W = I) it equals numpy's pinv."""
    rng = np.random.default_rng(6)
    d_matrix = rng.normal(size=(9, 4))
    pinv = left_pseudoinverse(d_matrix)
    np.testing.assert_allclose(pinv @ d_matrix, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(pinv, np.linalg.pinv(d_matrix), atol=1e-12)
    weighted = left_pseudoinverse(d_matrix, rng.uniform(1, 3, 9))
    np.testing.assert_allclose(weighted @ d_matrix, np.eye(4), atol=1e-12)


def test_right_pseudoinverse_and_projector_under_determined():
    """D D⁺ = I, D⁺ d is the minimum-norm solution (= pinv), D N = 0, N² = N = Nᵀ, rank n - m."""
    rng = np.random.default_rng(7)
    d_matrix = rng.normal(size=(3, 7))
    pinv = right_pseudoinverse(d_matrix)
    np.testing.assert_allclose(d_matrix @ pinv, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(pinv, np.linalg.pinv(d_matrix), atol=1e-12)
    proj = null_space_projector(d_matrix)
    assert np.abs(d_matrix @ proj).max() < 1e-12
    np.testing.assert_allclose(proj @ proj, proj, atol=1e-12)
    np.testing.assert_allclose(proj, proj.T, atol=1e-12)
    assert np.linalg.matrix_rank(proj) == 4


def test_reduced_null_space_spans_the_null_space():
    """N_red (n × (n-m)) has D N_red = 0, full column rank, the same span as N (3.52), and
    u = D⁺d + N_red u_red solves D u = d for any u_red (3.55)."""
    rng = np.random.default_rng(8)
    d_matrix = rng.normal(size=(3, 7))
    n_red = reduced_null_space(d_matrix)
    assert n_red.shape == (7, 4)
    assert np.abs(d_matrix @ n_red).max() < 1e-12
    np.testing.assert_array_equal(n_red[3:], np.eye(4))
    assert np.linalg.matrix_rank(n_red) == 4
    assert np.linalg.matrix_rank(np.hstack((n_red, null_space_projector(d_matrix)))) == 4
    d_des = rng.normal(size=3)
    u = right_pseudoinverse(d_matrix) @ d_des + n_red @ rng.normal(size=4)
    np.testing.assert_allclose(d_matrix @ u, d_des, atol=1e-12)


def test_reduced_null_space_with_singular_leading_block():
    """When the first m columns are dependent, other independent columns are chosen and
    D N_red = 0 still holds; explicit dependent columns are rejected."""
    rng = np.random.default_rng(9)
    d_matrix = rng.normal(size=(2, 5))
    d_matrix[:, 1] = 2.0 * d_matrix[:, 0]
    idx = independent_columns(d_matrix)
    assert not {0, 1} <= set(idx.tolist())
    n_red = reduced_null_space(d_matrix)
    assert np.abs(d_matrix @ n_red).max() < 1e-12 and np.linalg.matrix_rank(n_red) == 3
    with pytest.raises(ConfigError):
        reduced_null_space(d_matrix, columns=[0, 1])
    np.testing.assert_allclose(d_matrix @ reduced_null_space(d_matrix, columns=[2, 4]), 0,
                               atol=1e-12)


def test_rank_deficient_and_bad_inputs_raise():
    """Rank-deficient inversions, bad shapes and non-symmetric weights raise ConfigError."""
    rank1 = np.outer([1.0, 2.0], [1.0, 0.0, 1.0])
    with pytest.raises(ConfigError):
        right_pseudoinverse(rank1)
    with pytest.raises(ConfigError):
        left_pseudoinverse(rank1.T @ np.ones((2, 2)))
    with pytest.raises(ConfigError):
        null_space_projector(rank1)
    with pytest.raises(ConfigError):
        reduced_null_space(np.ones((3, 2)))
    with pytest.raises(ConfigError):
        damped_pseudoinverse(np.eye(2), weight=np.ones(3))
    with pytest.raises(ConfigError):
        damped_pseudoinverse(np.eye(2), weight=[[1.0, 0.5], [0.0, 1.0]])
    with pytest.raises(ConfigError):
        damped_least_squares(np.eye(2), [1.0, 2.0, 3.0])
    # Damping makes the rank-deficient case well posed.
    assert damped_pseudoinverse(rank1, damping=1e-3).shape == (3, 2)
