"""Decision-variable layout ``u = [τ_act; p]`` (4.6) and the friction-pyramid contact model
(4.1)-(4.4).

Each foot carries ``corners_per_foot`` contact points (the sole corners) and each point
``edges_per_corner`` unit forces along the edges of a pyramid inscribed in the Coulomb cone
(edges on the cone surface, so every non-negative combination lies inside the cone).  The
force at corner ``c`` is ``f_c = U p_c`` with ``U`` the ``(3, edges)`` edge matrix and
``p_c >= 0`` the magnitudes (4.1).  With 4 corners x 4 edges a foot has 16 magnitudes; the
map from them to the 6-D foot wrench has a 10-D null space, damped by the regularisation
task (4.28).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array, check_positive


@dataclass(frozen=True)
class DecisionLayout:
    """Named slices of ``u = [τ_act; p_left; p_right]``.

    Attributes:
        num_torques: Number of actuated joints ``n_act``.
        num_feet: Number of feet (contact end effectors).
        corners_per_foot: Contact points per foot.
        edges_per_corner: Pyramid edges (unit forces) per contact point.
    """

    num_torques: int
    num_feet: int = 2
    corners_per_foot: int = 4
    edges_per_corner: int = 4

    def __post_init__(self) -> None:
        for name in ("num_torques", "num_feet", "corners_per_foot", "edges_per_corner"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or value < 1:
                raise ConfigError(f"{name}={value!r} must be an integer >= 1")
        if self.edges_per_corner < 3:
            raise ConfigError(f"edges_per_corner={self.edges_per_corner!r} must be >= 3")

    @property
    def forces_per_foot(self) -> int:
        """Force magnitudes per foot (16 for 4 corners x 4 edges)."""
        return self.corners_per_foot * self.edges_per_corner

    @property
    def num_forces(self) -> int:
        """Total number of force magnitudes ``n_p``."""
        return self.num_feet * self.forces_per_foot

    @property
    def size(self) -> int:
        """``n_u = n_act + n_p``."""
        return self.num_torques + self.num_forces

    @property
    def torques(self) -> slice:
        """Slice of ``τ_act`` [N m] in ``u``."""
        return slice(0, self.num_torques)

    @property
    def forces(self) -> slice:
        """Slice of all force magnitudes ``p`` [N] in ``u``."""
        return slice(self.num_torques, self.size)

    def foot_forces(self, foot: int) -> slice:
        """Slice of the magnitudes of foot ``foot`` (0 = left, 1 = right) in ``u``."""
        if not 0 <= foot < self.num_feet:
            raise ConfigError(f"foot={foot!r} must be in [0, {self.num_feet})")
        start = self.num_torques + foot * self.forces_per_foot
        return slice(start, start + self.forces_per_foot)

    def names(self, torque_names=None) -> list[str]:
        """A label per entry of ``u`` (``tau[<joint>]``, ``p[<foot>,<corner>,<edge>]``)."""
        torque_names = torque_names or [str(i) for i in range(self.num_torques)]
        labels = [f"tau[{n}]" for n in torque_names]
        for k in range(self.num_feet):
            for c in range(self.corners_per_foot):
                labels += [f"p[{k},{c},{e}]" for e in range(self.edges_per_corner)]
        return labels


def pyramid_edges(friction: float, num_edges: int = 4, normal=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Unit edge directions ``U`` (3, num_edges) of a pyramid inscribed in the friction cone.

    Edge ``e`` is ``(n + μ t_e)/sqrt(1 + μ²)`` with tangents ``t_e`` spread evenly around
    the normal ``n`` (the first along the tangent closest to world x), i.e. it lies on the
    cone surface ``‖f_t‖ = μ f_n``.

    Args:
        friction: Coulomb coefficient ``μ`` [-], > 0.
        num_edges: Number of edges (>= 3).
        normal: Contact normal (normalised here).
    """
    mu = check_positive("friction", friction)
    n = as_finite_array("normal", normal, (3,))
    norm = np.linalg.norm(n)
    if norm == 0.0:
        raise ConfigError(f"normal={n.tolist()!r} must be non-zero")
    n = n / norm
    seed = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = seed - n * (seed @ n)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    angles = 2.0 * np.pi * np.arange(num_edges) / num_edges
    tangents = np.outer(t1, np.cos(angles)) + np.outer(t2, np.sin(angles))
    return (n[:, None] + mu * tangents) / np.sqrt(1.0 + mu * mu)


def foot_force_basis(edges: np.ndarray, corners_per_foot: int) -> np.ndarray:
    """Block-diagonal map ``E`` (3 nc, nc ne) from a foot's magnitudes to its corner forces.

    ``f = E p_foot`` stacks the corner forces ``[f_0; f_1; …]`` in the row order of Drake's
    multi-point translational Jacobians, so that ``Jcᵀ E`` maps ``p_foot`` to generalized
    forces (the foot's part of ``Σ Jᵀ A_p p`` in (4.5)).
    """
    return np.kron(np.eye(corners_per_foot), edges)
