"""Decision layout, friction pyramid and contact wrench maps (4.1)-(4.4), (4.12)-(4.13)."""

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.wbc.layout import DecisionLayout, foot_force_basis, pyramid_edges
from loco_drake.wbc.tasks import contact_wrench, contact_wrench_map, task_cost


def test_layout_slices_partition_u():
    """Torque and per-foot force slices are disjoint, contiguous and cover u exactly."""
    lay = DecisionLayout(22)
    assert lay.forces_per_foot == 16 and lay.size == 22 + 32
    idx = np.concatenate([np.arange(lay.size)[lay.torques]] +
                         [np.arange(lay.size)[lay.foot_forces(k)] for k in range(2)])
    np.testing.assert_array_equal(idx, np.arange(lay.size))
    assert len(lay.names()) == lay.size
    with pytest.raises(ConfigError, match="foot=2"):
        lay.foot_forces(2)
    with pytest.raises(ConfigError, match="num_torques"):
        DecisionLayout(0)


@pytest.mark.parametrize("mu", [0.3, 0.8, 1.5])
def test_pyramid_edges_lie_on_the_friction_cone(mu):
    """Every edge is a unit vector with tangential/normal ratio exactly mu, and the edges
    span the tangent plane symmetrically (they sum to a purely normal vector)."""
    U = pyramid_edges(mu)
    np.testing.assert_allclose(np.linalg.norm(U, axis=0), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.hypot(U[0], U[1]) / U[2], mu, rtol=1e-12)
    np.testing.assert_allclose(U.sum(axis=1)[:2], 0.0, atol=1e-12)
    assert np.all(U[2] > 0)


def test_pyramid_edges_reject_bad_friction():
    """friction <= 0 is a ConfigError naming the field."""
    with pytest.raises(ConfigError, match="friction"):
        pyramid_edges(0.0)
    with pytest.raises(ConfigError, match="friction"):
        pyramid_edges(-0.5)


def test_foot_force_basis_maps_magnitudes_to_corner_forces():
    """E p stacks U p_c per corner in the row order of multi-point Jacobians."""
    rng = np.random.default_rng(0)
    U = pyramid_edges(0.7)
    E = foot_force_basis(U, 4)
    p = rng.random(16)
    np.testing.assert_allclose(E @ p, (p.reshape(4, 4) @ U.T).ravel(), atol=1e-14)


def test_contact_wrench_map_matches_cross_products():
    """A p equals [Σ (p_c - P) × f_c; Σ f_c] computed with numpy.cross, for both helpers."""
    rng = np.random.default_rng(1)
    r, P, U, p = rng.normal(size=(8, 3)), rng.normal(size=3), pyramid_edges(0.6), rng.random(32)
    f = p.reshape(8, 4) @ U.T
    expected = np.concatenate((np.cross(r - P, f).sum(0), f.sum(0)))
    np.testing.assert_allclose(contact_wrench_map(r, U, P) @ p, expected, atol=1e-12)
    np.testing.assert_allclose(contact_wrench(r, U, P, p), expected, atol=1e-12)


def test_task_cost_is_the_weighted_least_squares_expansion():
    """½‖Du - d‖²_W = ½ uᵀHu + fᵀu + const with (H, f) from task_cost (4.30)."""
    rng = np.random.default_rng(2)
    D, d, w = rng.normal(size=(5, 7)), rng.normal(size=5), rng.random(5)
    H, f = task_cost(D, d, w)
    const = 0.5 * d @ (w * d)
    for _ in range(3):
        u = rng.normal(size=7)
        lhs = 0.5 * (D @ u - d) @ (w * (D @ u - d))
        assert lhs == pytest.approx(0.5 * u @ H @ u + f @ u + const, rel=1e-12)
