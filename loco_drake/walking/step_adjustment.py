"""Step adjustment: point-foot variant of §5.4.1 and waypoint shifts for (5.64)–(5.67).

Point-mass model with massless point feet: the leg can only push along the line foot→CoM,
so a desired eCMP is projected onto that line (5.87), and the next foothold is moved so
that a constant VRP over the next step carries the predicted DCM to its reference end
point (§5.4.1).  The dynamics used for prediction is ``ẍ = (x - r_vrp)/b²`` (5.31).

The finite-foot adjustment of §5.3.3 uses :func:`~loco_drake.walking.dcm_plan.
step_adjustment_gains` and :func:`~loco_drake.walking.dcm_plan.step_adjustment_offset`;
:func:`adjust_waypoints` applies the resulting offset.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from loco_drake.errors import ConfigError, InfeasibleError
from loco_drake.tools.validation import (
    as_finite_array,
    check_nonnegative,
    check_positive,
    short_repr,
)


def project_ecmp_point_foot(com, foot, ecmp_desired) -> np.ndarray:
    """Closest eCMP [m] a point foot can realise: projection onto the line CoM→foot (5.87).

    ``r = x + u uᵀ(r_des - x)`` with ``u`` the unit vector from the CoM ``x`` to the foot.
    A foot can only push: if the projection falls on the far side of the CoM (``uᵀ(r_des -
    x) ≤ 0``, the force would pull the CoM towards the foot) the CoM itself is returned,
    i.e. zero external force (free fall).

    Raises:
        ConfigError: the foot coincides with the CoM, or an input is not a finite (3,)
            vector.
    """
    try:
        x = np.asarray(com, dtype=float)
        p = np.asarray(foot, dtype=float)
        r = np.asarray(ecmp_desired, dtype=float)
        ok = x.shape == p.shape == r.shape == (3,)
    except (TypeError, ValueError):
        ok = False
    if not ok:
        _check_vectors(com=com, foot=foot, ecmp_desired=ecmp_desired)
    axis = p - x
    length = math.sqrt(float(axis @ axis))
    if not math.isfinite(length + float(axis @ (r - x))):
        _check_vectors(com=com, foot=foot, ecmp_desired=ecmp_desired)
        raise ConfigError(f"foot={foot!r} and com={com!r} are too far apart (overflow)")
    if not length > 1e-9:
        raise ConfigError(f"foot={foot!r} coincides with com={com!r}: no leg direction")
    u = axis / length
    reach = float(u @ (r - x))
    if reach <= 0.0:
        return x.copy()
    return x + reach * u


def predict_state(x, xd, ecmp, b: float, horizon: float, g: float = 9.81):
    """CoM position [m], velocity [m/s] and DCM [m] after ``horizon`` [s] at constant eCMP.

    Analytic solution of ``ẍ = (x - r_vrp)/b²`` with ``r_vrp = r_ecmp + b² g ẑ``: the DCM
    ``ξ = x + b ẋ`` obeys ``ξ(t) = r + e^{t/b}(ξ₀ - r)`` and ``ζ = x - b ẋ`` obeys
    ``ζ(t) = r + e^{-t/b}(ζ₀ - r)``.  It assumes the commanded eCMP is realised for the
    whole horizon (on a point foot: that it lies on the leg line, see (5.87)).
    """
    horizon = check_nonnegative("horizon", horizon)
    check_positive("b", b)
    check_positive("g", g)
    x, xd = as_finite_array("x", x, (3,)), as_finite_array("xd", xd, (3,))
    r = as_finite_array("ecmp", ecmp, (3,)).copy()
    r[2] += b * b * g
    xi0, zeta0 = x + b * xd, x - b * xd
    try:
        growth = math.exp(horizon / b)
    except OverflowError as exc:
        raise ConfigError(f"horizon={horizon!r} is too long for b={b!r}: e^(horizon/b) "
                          "overflows") from exc
    xi = r + growth * (xi0 - r)
    zeta = r + math.exp(-horizon / b) * (zeta0 - r)
    return 0.5 * (xi + zeta), (xi - zeta) / (2.0 * b), xi


def ideal_constant_vrp(xi_ini, xi_end, step_time: float, b: float) -> np.ndarray:
    """Constant VRP [m] moving the DCM from ``xi_ini`` to ``xi_end`` in ``step_time`` [s].

    (5.42) solved for a constant VRP: ``r = (ξ_ini - E ξ_end)/(1 - E)``, ``E = e^{-T/b}``.
    """
    step_time = check_positive("step_time", step_time)
    check_positive("b", b)
    E = math.exp(-step_time / b)
    xi_ini = as_finite_array("xi_ini", xi_ini, (3,))
    xi_end = as_finite_array("xi_end", xi_end, (3,))
    if E == 1.0:
        raise ConfigError(f"step_time={step_time!r} is too short for b={b!r}: no VRP moves the "
                          "DCM in no time")
    return (xi_ini - E * xi_end) / (1.0 - E)


def adjusted_foothold(
    x_ini_est,
    xi_ini_est,
    xi_end_ref,
    step_time: float,
    b: float,
    dz_vrp: float,
    ground_height_fn: Callable,
    max_reach: float = 1.5,
    samples: int = 32,
    tol: float = 1e-9,
    max_iter: int = 60,
) -> np.ndarray:
    """Adjusted point-foot foothold [m] for the next step (§5.4.1, Fig. 5.10).

    The ideal constant VRP :func:`ideal_constant_vrp` carries the estimated DCM at the
    transition ``xi_ini_est`` to the reference end ``xi_end_ref`` within ``step_time``; its
    eCMP is ``r_vrp - dz_vrp ẑ``.  The foothold is the first intersection of the ray from
    the estimated CoM ``x_ini_est`` through that eCMP with the ground ``z = h(x, y)``.

    The ray is sampled at ``samples`` points up to ``max_reach`` [m] (``h`` is called on
    arrays ``x, y``); the first sign change of ``z - h`` is refined by a safeguarded secant
    (Illinois) iteration to ``tol`` [m].  Ground features thinner than
    ``max_reach/samples`` can be missed.

    Raises:
        InfeasibleError: the CoM is not above the ground, the eCMP coincides with the CoM,
            or the ray does not reach the ground within ``max_reach``.
    """
    x0 = as_finite_array("x_ini_est", x_ini_est, (3,))
    max_reach = check_positive("max_reach", max_reach)
    if not callable(ground_height_fn):
        raise ConfigError(f"ground_height_fn={short_repr(ground_height_fn)} must be callable")
    _check_count("samples", samples)
    _check_count("max_iter", max_iter)
    check_nonnegative("tol", tol)
    as_finite_array("xi_ini_est", xi_ini_est, (3,))
    as_finite_array("xi_end_ref", xi_end_ref, (3,))
    vrp = ideal_constant_vrp(xi_ini_est, xi_end_ref, step_time, b)
    ecmp = vrp - np.array([0.0, 0.0, check_positive("dz_vrp", dz_vrp)])
    direction = ecmp - x0
    norm = math.sqrt(float(direction @ direction))
    if not norm > 1e-12:
        raise InfeasibleError(f"ideal eCMP {ecmp} coincides with the CoM {x0}: no leg line")
    u = direction / norm

    def gap(lam):
        p = x0 + np.multiply.outer(lam, u)
        try:
            h = np.asarray(ground_height_fn(p[..., 0], p[..., 1]), dtype=float)
            return p[..., 2] - h
        except (TypeError, ValueError) as exc:
            raise ConfigError("ground_height_fn must return numbers shaped like its input") from exc

    lam = np.linspace(0.0, max_reach, int(samples) + 1)
    f = gap(lam)
    if f.shape != lam.shape or not np.all(np.isfinite(f)):
        raise ConfigError("ground_height_fn must return finite heights shaped like its input")
    if f[0] <= 0.0:
        raise InfeasibleError(f"x_ini_est={x0} is not above the ground (gap {f[0]:.3g} m)")
    hits = np.flatnonzero(f <= 0.0)
    if hits.size == 0:
        raise InfeasibleError(
            f"the leg line from {x0} through the ideal eCMP {ecmp} does not meet the ground "
            f"within max_reach={max_reach!r} m"
        )
    k = int(hits[0])
    lam_star = _illinois(
        lambda s: float(gap(np.array(s))), lam[k - 1], lam[k], f[k - 1], f[k], tol, int(max_iter)
    )
    p = x0 + lam_star * u
    p[2] = float(np.asarray(ground_height_fn(np.array([p[0]]), np.array([p[1]]))).reshape(-1)[0])
    return p


def _check_vectors(**vectors) -> None:
    """Raise :class:`ConfigError` naming the first argument that is not a finite (3,) vector."""
    for name, value in vectors.items():
        as_finite_array(name, value, (3,))


def _check_count(name: str, value) -> None:
    """Raise unless ``value`` is a whole number >= 1 (an int, or a float without fraction)."""
    ok = not isinstance(value, bool) and isinstance(value, (int, float, np.integer, np.floating))
    if not (ok and math.isfinite(value) and value == int(value) and value >= 1):
        raise ConfigError(f"{name}={short_repr(value)} must be a whole number >= 1")


def _illinois(fn, a, b, fa, fb, tol, max_iter):
    """Root of ``fn`` in ``[a, b]`` with ``fa > 0 ≥ fb`` (regula falsi, Illinois variant)."""
    if fb == 0.0:
        return b
    side = 0
    for _ in range(max_iter):
        c = b - fb * (b - a) / (fb - fa)
        fc = fn(c)
        if abs(fc) < tol or abs(b - a) < tol:
            return c
        if (fc > 0) == (fb > 0):
            b, fb = c, fc
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a, fa = c, fc
            if side == 1:
                fb *= 0.5
            side = 1
    return c


def adjust_waypoints(waypoints, adjustable, delta) -> np.ndarray:
    """Copy of ``waypoints`` (N, 3) [m] with the ``adjustable`` (N,) rows shifted by ``delta``.

    The common shift ``Δr`` of (5.64); see :func:`~loco_drake.walking.dcm_plan.
    step_adjustment_offset`.
    """
    W = as_finite_array("waypoints", waypoints, (None, 3)).copy()
    mask = np.asarray(adjustable)
    if mask.shape != (W.shape[0],) or mask.dtype != bool:
        raise ConfigError(
            f"adjustable must be a bool array of shape ({W.shape[0]},), got "
            f"{mask.dtype} {mask.shape}"
        )
    W[mask] += as_finite_array("delta", delta, (3,))
    return W
