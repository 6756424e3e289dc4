"""Height-field ground surfaces for the point-mass scenarios (Figs. 5.9, 5.10, 6.11).

A :class:`Terrain` is a function ``z = h(x, y)`` [m] over the plane, built from a named kind
and its parameters (so it pickles and can be sent to worker processes):

- ``flat``: constant height.
- ``crater``: a smooth radial bowl with a raised rim, heights from -0.10 m (bottom) to
  +0.50 m (rim) along the walking path ``y = 0`` through its centre, like the crater of
  Fig. 5.9.
- ``steps``: stairs along x, piecewise-constant heights between edges.
- ``stepping_stones``: axis-aligned boxes with flat tops; elsewhere the height is ``base``.
"""

from __future__ import annotations

import itertools

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array, check_positive

_KINDS = ("flat", "crater", "steps", "stepping_stones")


class Terrain:
    """A ground surface ``z = h(x, y)`` [m]; build it with the class-method constructors."""

    def __init__(self, kind: str, **params) -> None:
        if kind not in _KINDS:
            raise ConfigError(f"kind={kind!r} is not one of {list(_KINDS)}")
        self.kind = kind
        self.params = params

    # ----------------------------------------------------------------- constructors
    @classmethod
    def flat(cls, z: float = 0.0) -> Terrain:
        """Flat ground at height ``z`` [m]."""
        return cls("flat", z=float(as_finite_array("z", z, ())))

    @classmethod
    def crater(
        cls,
        center=(3.0, 0.0),
        rim_radius: float = 1.25,
        outer_radius: float = 2.5,
        rim_height: float = 0.5,
        bottom_height: float = -0.1,
    ) -> Terrain:
        """A crater: radial profile of a bowl inside a raised rim, flat (z = 0) outside.

        With ``r`` the distance [m] from ``center``, ``R = rim_radius``, ``R_o = outer_radius``:

        - ``r ≤ R``: ``h = z_bot + (z_rim - z_bot)(1 - cos(π r / R)) / 2`` (bowl up to the rim),
        - ``R < r < R_o``: ``h = z_rim (1 + cos(π (r - R)/(R_o - R))) / 2`` (outer flank),
        - ``r ≥ R_o``: ``h = 0``.

        The profile has zero slope at the centre, on the rim and at ``R_o``, so heights and
        normals are continuous (C¹). With the defaults a straight walk along ``y = 0`` from
        x = 0 to 6 m starts and ends on flat ground, climbs to +0.50 m on the rim at
        x = 1.75 m and 4.25 m and passes the bottom, -0.10 m, at x = 3 m; the steepest slope
        is 37° (inner flank); 0.3 m steps along the path change height by at most 0.22 m.

        Args:
            center: crater centre (x, y) [m].
            rim_radius: radius [m] of the rim crest.
            outer_radius: radius [m] where the outer flank meets the ground (> rim_radius).
            rim_height: height of the rim crest [m].
            bottom_height: height at the centre [m].
        """
        c = as_finite_array("center", center, (2,))
        rim = check_positive("rim_radius", rim_radius)
        outer = check_positive("outer_radius", outer_radius)
        if outer <= rim:
            raise ConfigError(f"outer_radius={outer_radius!r} must be > rim_radius={rim!r}")
        return cls(
            "crater",
            center=(float(c[0]), float(c[1])),
            rim_radius=rim,
            outer_radius=outer,
            rim_height=float(as_finite_array("rim_height", rim_height, ())),
            bottom_height=float(as_finite_array("bottom_height", bottom_height, ())),
        )

    @classmethod
    def steps(cls, edges_x, heights) -> Terrain:
        """Stairs along x: ``heights[0]`` for ``x < edges_x[0]``, ``heights[i]`` for
        ``edges_x[i-1] ≤ x < edges_x[i]``, ``heights[-1]`` for ``x ≥ edges_x[-1]`` [m].

        Args:
            edges_x: strictly increasing step edges [m], shape (K,).
            heights: heights [m] of the K + 1 segments.
        """
        edges = as_finite_array("edges_x", edges_x, (None,))
        h = as_finite_array("heights", heights, (edges.size + 1,))
        if np.any(np.diff(edges) <= 0.0):
            raise ConfigError(f"edges_x={edges.tolist()!r} must be strictly increasing")
        return cls("steps", edges_x=tuple(edges.tolist()), heights=tuple(h.tolist()))

    @classmethod
    def stepping_stones(cls, centers, half_sizes, base: float = -1.0) -> Terrain:
        """Boxes with flat tops; the height elsewhere is ``base`` [m].

        Args:
            centers: top-face centres (x, y, z_top) [m], shape (K, 3).
            half_sizes: half extents (x, y) [m] of each top face, shape (K, 2), > 0.
            base: height [m] between the stones.
        """
        c = as_finite_array("centers", centers, (None, 3))
        hs = as_finite_array("half_sizes", half_sizes, (c.shape[0], 2))
        if np.any(hs <= 0.0):
            raise ConfigError(f"half_sizes={hs.tolist()!r} must all be > 0")
        return cls(
            "stepping_stones",
            centers=tuple(map(tuple, c.tolist())),
            half_sizes=tuple(map(tuple, hs.tolist())),
            base=float(as_finite_array("base", base, ())),
        )

    # ----------------------------------------------------------------- evaluation
    def height(self, x, y):
        """Ground height [m] at (x, y) [m]; arrays broadcast, scalars give a float."""
        if self.kind == "flat" and isinstance(x, float) and isinstance(y, float):
            return float(self.params["z"])  # the per-tick scalar query of flat ground
        xa, ya = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        z = getattr(self, f"_height_{self.kind}")(xa, ya)
        return float(z) if z.ndim == 0 else z

    def gradient(self, x, y) -> np.ndarray:
        """Slope ``[∂h/∂x, ∂h/∂y]`` [-], shape (..., 2); zero on piecewise-flat kinds."""
        xa, ya = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        if self.kind != "crater":
            return np.zeros(xa.shape + (2,))
        return self._gradient_crater(xa, ya)

    def normal(self, x, y) -> np.ndarray:
        """Upward unit surface normal, shape (..., 3): ``[-h_x, -h_y, 1] / norm``."""
        g = self.gradient(x, y)
        n = np.concatenate([-g, np.ones(g.shape[:-1] + (1,))], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    @property
    def is_piecewise_flat(self) -> bool:
        """True for kinds made of horizontal patches (drawn as boxes)."""
        return self.kind != "crater"

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return f"Terrain.{self.kind}({args})"

    def _height_flat(self, x, y):
        return np.full(x.shape, self.params["z"])

    def _crater_radius(self, x, y):
        cx, cy = self.params["center"]
        return np.hypot(x - cx, y - cy)

    def _height_crater(self, x, y):
        p = self.params
        r = self._crater_radius(x, y)
        rim, outer, zr, zb = p["rim_radius"], p["outer_radius"], p["rim_height"], p["bottom_height"]
        inner = zb + (zr - zb) * 0.5 * (1.0 - np.cos(np.pi * np.minimum(r, rim) / rim))
        s = np.clip((r - rim) / (outer - rim), 0.0, 1.0)
        flank = zr * 0.5 * (1.0 + np.cos(np.pi * s))
        return np.where(r <= rim, inner, flank)

    def _gradient_crater(self, x, y):
        p = self.params
        cx, cy = p["center"]
        r = self._crater_radius(x, y)
        rim, outer, zr, zb = p["rim_radius"], p["outer_radius"], p["rim_height"], p["bottom_height"]
        d_inner = (zr - zb) * np.pi / (2.0 * rim) * np.sin(np.pi * np.minimum(r, rim) / rim)
        s = np.clip((r - rim) / (outer - rim), 0.0, 1.0)
        d_flank = -zr * np.pi / (2.0 * (outer - rim)) * np.sin(np.pi * s)
        dh_dr = np.where(r <= rim, d_inner, d_flank)
        safe_r = np.where(r > 1e-12, r, 1.0)
        return np.stack([dh_dr * (x - cx) / safe_r, dh_dr * (y - cy) / safe_r], axis=-1)

    def _height_steps(self, x, y):
        edges = np.asarray(self.params["edges_x"])
        heights = np.asarray(self.params["heights"])
        return heights[np.searchsorted(edges, x, side="right")]

    def _height_stepping_stones(self, x, y):
        c = np.asarray(self.params["centers"])
        hs = np.asarray(self.params["half_sizes"])
        xf, yf = x.reshape(-1, 1), y.reshape(-1, 1)
        inside = (np.abs(xf - c[:, 0]) <= hs[:, 0]) & (np.abs(yf - c[:, 1]) <= hs[:, 1])
        tops = np.where(inside, c[:, 2], -np.inf).max(axis=1, initial=-np.inf)
        return np.maximum(tops, self.params["base"]).reshape(x.shape)

    # ----------------------------------------------------------------- drawing
    def grid(self, x_range, y_range, resolution: float = 0.05):
        """Sample the surface on a regular grid over a rectangle.

        Args:
            x_range: (x_min, x_max) [m].
            y_range: (y_min, y_max) [m].
            resolution: grid spacing [m] (at least 2 samples per axis).

        Returns:
            ``(X, Y, Z)``, each of shape (n_y, n_x) (``np.meshgrid`` "xy" indexing).
        """
        res = check_positive("resolution", resolution)
        xs = _samples("x_range", x_range, res)
        ys = _samples("y_range", y_range, res)
        X, Y = np.meshgrid(xs, ys)
        return X, Y, np.asarray(self.height(X, Y))

    def triangle_mesh(self, x_range, y_range, resolution: float = 0.05):
        """Triangle mesh of the surface over a rectangle.

        Returns:
            ``(vertices, faces)``: vertices [m] of shape (N, 3) and vertex indices of shape
            (M, 3), counter-clockwise seen from above (normals point up).
        """
        X, Y, Z = self.grid(x_range, y_range, resolution)
        ny, nx = X.shape
        vertices = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
        idx = np.arange(ny * nx).reshape(ny, nx)
        a, b = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
        c, d = idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
        faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
        return vertices, faces.astype(np.int32)

    def boxes(self, x_range, y_range, thickness: float = 0.3):
        """Boxes whose tops form the surface over a rectangle (piecewise-flat kinds).

        Returns:
            A list of ``(center (3,), size (3,))`` [m]; the base level of stepping stones is
            the last box. Raises :class:`ConfigError` for the crater (use a mesh).
        """
        if not self.is_piecewise_flat:
            raise ConfigError(f"kind={self.kind!r} has no box representation")
        (x0, x1), (y0, y1) = _range("x_range", x_range), _range("y_range", y_range)
        if self.kind == "flat":
            segments = [(x0, x1, self.params["z"])]
        elif self.kind == "steps":
            cuts = [x0] + [e for e in self.params["edges_x"] if x0 < e < x1] + [x1]
            segments = [(a, b, self.height(0.5 * (a + b), y0)) for a, b in itertools.pairwise(cuts)]
        else:
            out = []
            base = self.params["base"]
            for (cx, cy, cz), (hx, hy) in zip(self.params["centers"], self.params["half_sizes"]):
                depth = max(cz - base, 0.0) + thickness
                center = np.array([cx, cy, cz - 0.5 * depth])
                out.append((center, np.array([2 * hx, 2 * hy, depth])))
            out.append(
                (np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1), base - 0.5 * thickness]),
                 np.array([x1 - x0, y1 - y0, thickness]))
            )
            return out
        yc, ys = 0.5 * (y0 + y1), y1 - y0
        bottom = min(z for _, _, z in segments) - thickness
        return [
            (np.array([0.5 * (a + b), yc, 0.5 * (z + bottom)]), np.array([b - a, ys, z - bottom]))
            for a, b, z in segments
        ]


def _range(name: str, value) -> tuple[float, float]:
    lo, hi = as_finite_array(name, value, (2,))
    if not hi > lo:
        raise ConfigError(f"{name}={tuple(value)!r} must be increasing")
    return float(lo), float(hi)


def _samples(name: str, value, resolution: float) -> np.ndarray:
    lo, hi = _range(name, value)
    return np.linspace(lo, hi, max(2, int(np.ceil((hi - lo) / resolution)) + 1))
