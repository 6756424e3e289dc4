"""Asymptotic constraint attractors (ACA): constraint-compatible acceleration bounds (3.9)-(3.13).

For each joint (all arrays are vectorised over joints) the position-limit attractor

    q̈_pos(q_lim) = -λ1 λ2 (q - q_lim) + (λ1 + λ2) q̇                       (3.9)

and the velocity-limit attractor

    q̈_vel(q̇_lim) = λv (q̇ - q̇_lim)                                       (3.10)

converge to the limit without overshoot for real ``λ1, λ2, λv < 0``.  The feasible
accelerations lie between

    lower = max(q̈_pos(q_min), q̈_vel(-q̇_max))                             (3.11)
    upper = min(q̈_pos(q_max), q̈_vel(+q̇_max))                             (3.12)

and ``q̈_feas = max(lower, min(upper, q̈_des))`` (3.13).

Invariance: if ``q̈ <= q̈_pos(q_max)`` always holds, the quantity
``s = q̇ - λ_a (q - q_max)`` obeys ``ṡ <= λ_b s`` (``{λ_a, λ_b} = {λ1, λ2}``), so the set
``q̇ <= λ_a (q - q_max)`` is never left and ``q <= q_max`` holds for all time.  The
largest such set uses the faster eigenvalue: ``q̇ <= |λ_fast| (q_max - q)`` (likewise at
``q_min``).  Starting inside it, and with ``|q̇| <= q̇_max``, no limit is crossed.

Where the attractors conflict (``lower > upper``, only possible from states outside those
sets or with a joint range too short for the chosen eigenvalues) :func:`aca_bounds`
returns ``upper = lower``, the value (3.13) would pick, so the bounds always form a
non-empty box, e.g. for QP inequality rows on ``q̈``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array


@dataclass(frozen=True)
class AcaConfig:
    """Eigenvalues of the constraint attractors (real and negative).

    Attributes:
        position_eigenvalues: ``(λ1, λ2)`` of the position attractor (3.9) [1/s].
        velocity_eigenvalue: ``λv`` of the velocity attractor (3.10) [1/s].
    """

    position_eigenvalues: tuple[float, float] = (-20.0, -20.0)
    velocity_eigenvalue: float = -50.0

    def __post_init__(self) -> None:
        lam = self.position_eigenvalues
        if len(lam) != 2:
            raise ConfigError(f"position_eigenvalues={lam!r} must be a pair (λ1, λ2)")
        for name, value in (
            ("position_eigenvalues[0]", lam[0]),
            ("position_eigenvalues[1]", lam[1]),
            ("velocity_eigenvalue", self.velocity_eigenvalue),
        ):
            if isinstance(value, complex) or not np.isfinite(value) or not value < 0.0:
                raise ConfigError(f"{name}={value!r} must be real, finite and < 0")

    @property
    def stiffness(self) -> float:
        """``λ1 λ2`` [1/s²] (the proportional gain of (3.9) with its sign)."""
        return float(self.position_eigenvalues[0] * self.position_eigenvalues[1])

    @property
    def damping(self) -> float:
        """``λ1 + λ2`` [1/s] (the velocity gain of (3.9))."""
        return float(self.position_eigenvalues[0] + self.position_eigenvalues[1])

    @property
    def fastest_position_eigenvalue(self) -> float:
        """``min(λ1, λ2)`` [1/s]: sets the invariant approach-speed bound in the module doc."""
        return float(min(self.position_eigenvalues))


def position_attractor(q, qd, q_limit, config: AcaConfig) -> np.ndarray:
    """ACA acceleration (3.9) towards a position limit ``q_limit`` [rad or m], in [·/s²]."""
    return -config.stiffness * (q - q_limit) + config.damping * qd


def velocity_attractor(qd, qd_limit, config: AcaConfig) -> np.ndarray:
    """ACA acceleration (3.10) towards a velocity limit ``qd_limit`` [·/s], in [·/s²]."""
    return config.velocity_eigenvalue * (qd - qd_limit)


def aca_bounds(
    q, qd, q_min, q_max, qd_max, config: AcaConfig | None = None, validate: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Constraint-compatible acceleration bounds (3.11)-(3.12), vectorised over joints.

    Args:
        q: Joint positions ``(n,)`` [rad or m].
        qd: Joint velocities ``(n,)`` [·/s].
        q_min, q_max: Position limits ``(n,)`` with ``q_min < q_max``.
        qd_max: Speed limits ``(n,)`` > 0 (the velocity range is ``[-qd_max, qd_max]``).
        config: Attractor eigenvalues; defaults to :class:`AcaConfig()`.
        validate: Check shapes, finiteness and limit ordering (skip in a hot loop once the
            limits are known to be valid).

    Returns:
        ``(qdd_lower, qdd_upper)``, each ``(n,)`` [·/s²], with ``qdd_lower <= qdd_upper``.
    """
    config = AcaConfig() if config is None else config
    if validate:
        q, qd, q_min, q_max, qd_max = _validate(q, qd, q_min, q_max, qd_max)
    lower = np.maximum(
        position_attractor(q, qd, q_min, config), velocity_attractor(qd, -qd_max, config)
    )
    upper = np.minimum(
        position_attractor(q, qd, q_max, config), velocity_attractor(qd, qd_max, config)
    )
    return lower, np.maximum(upper, lower)


def clip(qdd_desired, qdd_lower, qdd_upper) -> np.ndarray:
    """Feasible acceleration ``max(lower, min(upper, q̈_des))`` (3.13)."""
    return np.maximum(qdd_lower, np.minimum(qdd_upper, qdd_desired))


def feasible_acceleration(
    qdd_desired, q, qd, q_min, q_max, qd_max, config: AcaConfig | None = None
) -> np.ndarray:
    """Convenience: :func:`aca_bounds` followed by :func:`clip`."""
    lower, upper = aca_bounds(q, qd, q_min, q_max, qd_max, config)
    return clip(np.asarray(qdd_desired, dtype=float), lower, upper)


def _validate(q, qd, q_min, q_max, qd_max):
    q = np.atleast_1d(as_finite_array("q", q))
    if q.ndim != 1:
        raise ConfigError(f"q has shape {q.shape}, expected (n,)")
    qd = as_finite_array("qd", np.atleast_1d(qd), q.shape)
    limits = []
    for name, value in (("q_min", q_min), ("q_max", q_max), ("qd_max", qd_max)):
        arr = as_finite_array(name, value)
        if arr.shape not in ((), q.shape):
            raise ConfigError(f"{name} has shape {arr.shape}, expected () or {q.shape}")
        limits.append(np.broadcast_to(arr, q.shape))
    q_min, q_max, qd_max = limits
    bad = np.flatnonzero(~(q_min < q_max))
    if bad.size:
        raise ConfigError(
            f"q_min={q_min[bad].tolist()!r} must be < q_max={q_max[bad].tolist()!r} "
            f"(joints {bad.tolist()})"
        )
    bad = np.flatnonzero(~(qd_max > 0.0))
    if bad.size:
        raise ConfigError(f"qd_max={qd_max[bad].tolist()!r} must be > 0 (joints {bad.tolist()})")
    return q, qd, q_min, q_max, qd_max
