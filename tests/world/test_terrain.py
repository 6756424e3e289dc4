"""Tests of the height-field terrains."""

import pickle

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.world.terrain import Terrain


def test_flat_values_and_shapes():
    """Flat ground is constant, keeps input shapes and gives a float for scalars."""
    t = Terrain.flat(0.25)
    assert t.height(1.0, -2.0) == 0.25
    assert isinstance(t.height(1.0, -2.0), float)
    x = np.linspace(0, 1, 12).reshape(3, 4)
    assert t.height(x, 0.0).shape == (3, 4)
    np.testing.assert_array_equal(t.normal(x, x), np.broadcast_to([0, 0, 1.0], (3, 4, 3)))


def test_crater_height_range_along_path():
    """Along y = 0 the default crater spans exactly -0.10 m to +0.50 m and is 0 at both ends."""
    t = Terrain.crater()
    x = np.linspace(0.0, 6.0, 6001)
    z = t.height(x, np.zeros_like(x))
    assert abs(z.min() - (-0.10)) < 1e-9
    assert abs(z.max() - 0.50) < 1e-6
    assert abs(z[0]) < 1e-12 and abs(z[-1]) < 1e-12
    assert abs(t.height(3.0, 0.0) + 0.10) < 1e-12  # bottom at the centre
    assert abs(t.height(1.75, 0.0) - 0.50) < 1e-12  # rim crest
    # Height change over any 0.3 m step along the path stays below 0.23 m.
    assert np.max(np.abs(z[300:] - z[:-300])) < 0.23


def test_crater_vectorised_matches_pointwise():
    """Evaluating on an array gives the same numbers as a loop over points."""
    rng = np.random.default_rng(0)
    t = Terrain.crater(center=(1.0, 0.5), rim_radius=1.0, outer_radius=2.0)
    pts = rng.uniform(-2, 4, size=(50, 2))
    vec = t.height(pts[:, 0], pts[:, 1])
    loop = np.array([t.height(px, py) for px, py in pts])
    np.testing.assert_array_equal(vec, loop)
    assert t.normal(pts[:, 0], pts[:, 1]).shape == (50, 3)


def test_crater_normals_match_finite_differences():
    """The analytic normal equals the normalised [-h_x, -h_y, 1] from central differences."""
    rng = np.random.default_rng(1)
    t = Terrain.crater()
    pts = rng.uniform([0.0, -2.6], [6.0, 2.6], size=(200, 2))
    x, y, eps = pts[:, 0], pts[:, 1], 1e-6
    hx = (t.height(x + eps, y) - t.height(x - eps, y)) / (2 * eps)
    hy = (t.height(x, y + eps) - t.height(x, y - eps)) / (2 * eps)
    n_fd = np.stack([-hx, -hy, np.ones_like(hx)], axis=1)
    n_fd /= np.linalg.norm(n_fd, axis=1, keepdims=True)
    np.testing.assert_allclose(t.normal(x, y), n_fd, atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(t.normal(x, y), axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(t.normal(3.0, 0.0), [0, 0, 1], atol=1e-12)


def test_steps_piecewise_constant():
    """Stairs take heights[i] between edges, with the edge belonging to the upper segment."""
    t = Terrain.steps([1.0, 1.5, 2.0], [0.0, 0.12, 0.24, 0.12])
    x = np.array([-5.0, 0.999, 1.0, 1.2, 1.5, 1.99, 2.0, 9.0])
    np.testing.assert_array_equal(t.height(x, 3.0), [0, 0, 0.12, 0.12, 0.24, 0.24, 0.12, 0.12])
    np.testing.assert_array_equal(t.normal(x, 0.0)[:, 2], 1.0)
    boxes = t.boxes((0.0, 3.0), (-1.0, 1.0))
    assert len(boxes) == 4
    for (center, size), top in zip(boxes, [0.0, 0.12, 0.24, 0.12]):
        assert abs(center[2] + size[2] / 2 - top) < 1e-12


def test_stepping_stones_heights():
    """On a stone the height is its top; between stones it is the base level."""
    centers = [[0.0, 0.0, 0.0], [0.5, 0.2, 0.1], [1.0, -0.2, 0.05]]
    t = Terrain.stepping_stones(centers, [[0.1, 0.1]] * 3, base=-1.0)
    x = np.array([0.0, 0.59, 0.25, 1.05, 1.2])
    y = np.array([0.09, 0.2, 0.0, -0.25, 0.0])
    np.testing.assert_array_equal(t.height(x, y), [0.0, 0.1, -1.0, 0.05, -1.0])
    grid_z = t.grid((-0.5, 1.5), (-0.5, 0.5), 0.1)[2]
    assert grid_z.shape == (11, 21)
    assert set(np.unique(grid_z)) <= {-1.0, 0.0, 0.1, 0.05}
    assert len(t.boxes((-0.5, 1.5), (-0.5, 0.5))) == 4


def test_triangle_mesh_is_consistent():
    """Mesh vertices lie on the surface and faces point up (counter-clockwise from above)."""
    t = Terrain.crater()
    v, f = t.triangle_mesh((0, 6), (-2, 2), 0.25)
    np.testing.assert_allclose(v[:, 2], t.height(v[:, 0], v[:, 1]))
    assert f.max() < len(v) and f.dtype == np.int32
    e1, e2 = v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]
    assert np.all(np.cross(e1, e2)[:, 2] > 0)


def test_validation_and_pickling():
    """Bad constructor arguments raise ConfigError; terrains survive pickling."""
    with pytest.raises(ConfigError, match="edges_x"):
        Terrain.steps([1.0, 0.5], [0, 0, 0])
    with pytest.raises(ConfigError, match="heights"):
        Terrain.steps([1.0], [0.0])
    with pytest.raises(ConfigError, match="outer_radius"):
        Terrain.crater(rim_radius=2.0, outer_radius=1.0)
    with pytest.raises(ConfigError, match="half_sizes"):
        Terrain.stepping_stones([[0, 0, 0]], [[0.0, 0.1]])
    with pytest.raises(ConfigError, match="kind"):
        Terrain.crater().boxes((0, 1), (0, 1))
    t = pickle.loads(pickle.dumps(Terrain.crater()))
    assert abs(t.height(3.0, 0.0) + 0.1) < 1e-12
