"""Three-dimensional DCM tracking control (5.46)–(5.63) and leaning (5.77)–(5.86).

Point relations (5.20)–(5.33): DCM ``ξ = x + b ẋ``; VRP ``r_vrp = r_ecmp + Δz_vrp ẑ``
with ``Δz_vrp = b² g``; total force ``F_com = (m/b²)(x - r_vrp)``; external force
``F_ext = (m/b²)(x - r_ecmp)``.  On the point-mass model ``m ẍ = F_ext + m g_vec + F_p``
(``g_vec = [0, 0, -g]``) the DCM obeys ``ξ̇ = (ξ - r_vrp)/b + (b/m) F_p``.

The one-gain law (5.61) ``r_vrp,des = r_vrp,ref + (1 + b k_ξ)(ξ - ξ_ref)`` yields
``Δξ̇ = -k_ξ Δξ`` (5.60).  With a perturbation estimate ``F̂`` the leaning law (5.84)–(5.86)
tracks the shifted reference ``ξ_ref - (b²/m) F̂`` (5.79) instead, so that a constant known
perturbation leaves no DCM error with respect to it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import check_positive


@dataclass(frozen=True)
class DcmTrackingGains:
    """Gain of the DCM tracking law (5.60)–(5.63).

    Attributes:
        k_xi: DCM error convergence rate k_ξ [1/s], > 0.
    """

    k_xi: float

    def __post_init__(self):
        object.__setattr__(self, "k_xi", check_positive("k_xi", self.k_xi))

    def vrp_gains(self, b: float) -> tuple[float, float]:
        """``(r1, r2) = (0, 1 + b k_ξ)``: the two-gain form with ``λ1 = -1/b``, ``λ2 = -k_ξ``."""
        return 0.0, 1.0 + b * self.k_xi


@dataclass(frozen=True)
class DcmTwoGainTrackingGains:
    """Eigenvalues of the general DCM tracking law (5.47)–(5.52).

    Attributes:
        lambda1, lambda2: closed-loop eigenvalues of ``[x - ξ; ξ - ξ_ref]`` [1/s], < 0.
            ``lambda1 = -1/b`` leaves the CoM dynamics untouched and gives (5.61).
    """

    lambda1: float
    lambda2: float

    def __post_init__(self):
        for name in ("lambda1", "lambda2"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value < 0):
                raise ConfigError(f"{name}={value!r} must be finite and < 0")
            object.__setattr__(self, name, float(value))

    def vrp_gains(self, b: float) -> tuple[float, float]:
        """Pole placement (5.50)–(5.51): ``r1 = (1+bλ1)(1+bλ2)``, ``r2 = 1 + b²λ1λ2``."""
        l1, l2 = self.lambda1, self.lambda2
        return (1.0 + b * l1) * (1.0 + b * l2), 1.0 + b * b * l1 * l2


def dcm_from_state(x, xd, b: float) -> np.ndarray:
    """DCM ``ξ = x + b ẋ`` [m] (5.20) from CoM position [m] and velocity [m/s]."""
    return np.asarray(x, dtype=float) + b * np.asarray(xd, dtype=float)


def com_velocity_from_dcm(x, xi, b: float) -> np.ndarray:
    """CoM velocity ``ẋ = -(x - ξ)/b`` [m/s] (5.21)."""
    return (np.asarray(xi, dtype=float) - np.asarray(x, dtype=float)) / b


def desired_vrp(xi, xi_ref, r_vrp_ref, b: float, k_xi: float) -> np.ndarray:
    """Desired VRP ``r_vrp,ref + (1 + b k_ξ)(ξ - ξ_ref)`` [m] (5.61)."""
    xi, xi_ref = np.asarray(xi, dtype=float), np.asarray(xi_ref, dtype=float)
    return np.asarray(r_vrp_ref, dtype=float) + (1.0 + b * k_xi) * (xi - xi_ref)


def desired_vrp_two_gain(x, xi, xi_ref, r_vrp_ref, r1: float, r2: float) -> np.ndarray:
    """Desired VRP ``r_vrp,ref + r1 (x - ξ) + r2 (ξ - ξ_ref)`` [m] (5.47), (5.52)."""
    x, xi, xi_ref = (np.asarray(a, dtype=float) for a in (x, xi, xi_ref))
    return np.asarray(r_vrp_ref, dtype=float) + r1 * (x - xi) + r2 * (xi - xi_ref)


def external_force_from_vrp(x, r_vrp, b: float, mass: float, g: float = 9.81) -> np.ndarray:
    """External force ``(m/b²)(x - r_vrp) - m g_vec`` [N] that realises a VRP (5.33)."""
    f = (mass / (b * b)) * (np.asarray(x, dtype=float) - np.asarray(r_vrp, dtype=float))
    f[..., 2] += mass * g
    return f


def desired_external_force(
    x,
    xi,
    xi_ref,
    r_vrp_ref,
    b: float,
    k_xi: float,
    mass: float,
    g: float = 9.81,
    f_perturb=None,
) -> np.ndarray:
    """Desired external (leg) force [N] of the DCM tracking law (5.63) / leaning law (5.86).

    ``F = (m/b²)(x - r_vrp,ref - (1 + b k_ξ)(ξ - ξ_ref)) - m g_vec - (1 + b k_ξ) F̂``.

    Args:
        x: CoM position [m]; xi: DCM [m]; xi_ref, r_vrp_ref: unshifted DCM and VRP
            references at this instant [m].
        b: DCM time constant [s]; k_xi: DCM gain [1/s]; mass [kg]; g [m/s²].
        f_perturb: estimated perturbation force ``F̂`` [N] (None: no leaning, (5.63)).
    """
    gain = 1.0 + b * k_xi
    x, xi, xi_ref, r_ref = (np.asarray(a, dtype=float) for a in (x, xi, xi_ref, r_vrp_ref))
    f = (mass / (b * b)) * (x - r_ref - gain * (xi - xi_ref))
    f[..., 2] += mass * g
    if f_perturb is not None:
        f -= gain * np.asarray(f_perturb, dtype=float)
    return f


def desired_external_force_xyz(x, xi, xi_ref, r_vrp_ref, b: float, k_xi: float, mass: float,
                               g: float = 9.81, f_perturb=None) -> list[float]:
    """:func:`desired_external_force` for one instant, over plain floats.

    The same law (5.63) / (5.86) and the same floating-point operations, for sequences of
    three floats (``x``, ``xi``, ... as lists, tuples or (3,) arrays); returns
    ``[F_x, F_y, F_z]`` [N].  A control tick calls this: Python arithmetic on three numbers
    is several times faster than numpy's per-call overhead on (3,) arrays.
    """
    gain = 1.0 + b * k_xi
    scale = mass / (b * b)
    f = [scale * ((x[i] - r_vrp_ref[i]) - gain * (xi[i] - xi_ref[i])) for i in range(3)]
    f[2] += mass * g
    if f_perturb is not None:
        f = [f[i] - gain * f_perturb[i] for i in range(3)]
    return f


def shifted_dcm_reference(xi_ref, b: float, mass: float, f_perturb) -> np.ndarray:
    """Reference leaning into a perturbation: ``ξ_ref - (b²/m) F̂`` [m] (5.78)–(5.79)."""
    return np.asarray(xi_ref, dtype=float) - (b * b / mass) * np.asarray(f_perturb, dtype=float)


def ecmp_from_force(x, f_ext, b: float, mass: float) -> np.ndarray:
    """eCMP ``x - (b²/m) F_ext`` [m] encoding an external force [N] (5.27)."""
    return np.asarray(x, dtype=float) - (b * b / mass) * np.asarray(f_ext, dtype=float)


def force_from_ecmp(x, r_ecmp, b: float, mass: float) -> np.ndarray:
    """External force ``(m/b²)(x - r_ecmp)`` [N] of an eCMP [m] (5.27)."""
    return (mass / (b * b)) * (np.asarray(x, dtype=float) - np.asarray(r_ecmp, dtype=float))
