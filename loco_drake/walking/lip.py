"""Linear inverted pendulum and the 2D Capture Point (5.2)–(5.19).

The horizontal CoM ``x`` [m] of the LIP moves as ``ẍ = ω² (x - p)`` (5.3) over the ZMP
``p`` [m], with ``ω = sqrt(g/z)`` [1/s].  The Capture Point ``ξ = x + ẋ/ω`` (5.11)
diverges from a constant ZMP, ``ξ(t) = p + e^{ωt}(ξ_ini - p)`` (5.14), while the CoM
follows it, ``ẋ = -ω (x - ξ)`` (5.12).  All functions accept any trailing dimension
(typically 2: x and y).
"""

from __future__ import annotations

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array, check_nonnegative, check_positive


def lip_omega(com_height: float, g: float = 9.81) -> float:
    """Natural frequency ``ω = sqrt(g/z)`` [1/s] (5.4) for a CoM height ``z`` [m]."""
    return float(np.sqrt(check_positive("g", g) / check_positive("com_height", com_height)))


def capture_point(x, xd, omega: float) -> np.ndarray:
    """Capture Point ``ξ = x + ẋ/ω`` [m] (5.11) from CoM position [m] and velocity [m/s]."""
    return np.asarray(x, dtype=float) + np.asarray(xd, dtype=float) / omega


def lip_state_at(x0, xd0, zmp, omega: float, t: float) -> tuple[np.ndarray, np.ndarray]:
    """CoM position [m] and velocity [m/s] after ``t`` [s] over a constant ZMP (5.7)."""
    x0, xd0, p = (np.asarray(a, dtype=float) for a in (x0, xd0, zmp))
    c, s = np.cosh(omega * t), np.sinh(omega * t)
    x = c * (x0 - p) + s * xd0 / omega + p
    xd = omega * s * (x0 - p) + c * xd0
    return x, xd


def cp_evolution(xi_ini, zmp, omega: float, t) -> np.ndarray:
    """Capture Point ``p + e^{ωt} (ξ_ini - p)`` [m] after ``t`` [s] (5.14), (5.16)."""
    xi_ini, p = np.asarray(xi_ini, dtype=float), np.asarray(zmp, dtype=float)
    t = np.asarray(t, dtype=float)
    growth = np.exp(omega * t)[..., None] if t.ndim else np.exp(omega * t)
    return p + growth * (xi_ini - p)


def cp_velocity(xi, zmp, omega: float) -> np.ndarray:
    """Capture Point velocity ``ω (ξ - p)`` [m/s] (5.13), (5.17)."""
    return omega * (np.asarray(xi, dtype=float) - np.asarray(zmp, dtype=float))


def cp_backward_iteration(zmps, step_times, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Capture Point references over constant ZMPs by backward iteration (5.15).

    Step ``i`` stands on ``zmps[i]`` for ``step_times[i]``; the terminal constraint is
    ``ξ_end = zmps[-1]`` (the robot comes to rest over the last ZMP).

    Args:
        zmps: (N, d) reference ZMPs [m], N ≥ 2.
        step_times: (N-1,) step durations [s], each > 0.
        omega: LIP frequency [1/s], > 0.

    Returns:
        ``(xi_ini, xi_end)``, each (N-1, d) [m]: the Capture Point at the start and end of
        every step, with ``xi_end[i] = xi_ini[i+1]``.
    """
    p = as_finite_array("zmps", zmps)
    if p.ndim != 2 or p.shape[0] < 2:
        raise ConfigError(f"zmps has shape {p.shape}, expected (N >= 2, d)")
    T = as_finite_array("step_times", step_times, (p.shape[0] - 1,))
    if np.any(T <= 0):
        i = int(np.flatnonzero(T <= 0)[0])
        raise ConfigError(f"step_times[{i}]={T[i]!r} must be > 0")
    omega = check_positive("omega", omega)
    n = p.shape[0] - 1
    xi_ini = np.empty((n, p.shape[1]))
    xi_end = np.empty_like(xi_ini)
    xi = p[-1]
    decay = np.exp(-omega * T)
    for i in range(n - 1, -1, -1):
        xi_end[i] = xi
        xi = p[i] + decay[i] * (xi - p[i])
        xi_ini[i] = xi
    return xi_ini, xi_end


def cp_control(xi, xi_ref, zmp_ref, k: float, omega: float) -> np.ndarray:
    """Desired ZMP ``p_ref + (1 + k/ω)(ξ - ξ_ref)`` [m] (5.19).

    With this ZMP the Capture Point error obeys ``Δξ̇ = -k Δξ`` (5.18).

    Args:
        xi, xi_ref: measured and reference Capture Point [m].
        zmp_ref: reference ZMP belonging to ``xi_ref`` [m].
        k: Capture Point gain [1/s], ≥ 0.
        omega: LIP frequency [1/s], > 0.
    """
    k = check_nonnegative("k", k)
    omega = check_positive("omega", omega)
    err = np.asarray(xi, dtype=float) - np.asarray(xi_ref, dtype=float)
    return np.asarray(zmp_ref, dtype=float) + (1.0 + k / omega) * err
