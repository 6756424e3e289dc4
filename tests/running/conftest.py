"""Shared random BID planning cases (seeded) and independent numerical checks."""

from types import SimpleNamespace

import numpy as np
import pytest

G = 9.81

# Gauss–Legendre nodes on [0, 1]: exact for the polynomial integrands of degree ≤ 39.
_X, _W = np.polynomial.legendre.leggauss(20)
NODES01, WEIGHTS01 = 0.5 * (_X + 1.0), 0.5 * _W


def make_case(rng: np.random.Generator, n: int = 3, phase: str = "flight") -> dict:
    """A random feasible running situation with n previewed stances."""
    floors = rng.uniform(-0.08, 0.08, n)
    td = rng.uniform(0.85, 0.95, n)
    nxt = np.append(td[1:], td[-1])
    apex = nxt + rng.uniform(0.04, 0.12, n)
    stance = rng.uniform(0.2, 0.33, n)
    speed = rng.uniform(-1.0, 3.0)
    heading = rng.uniform(-np.pi, np.pi)
    direction = np.array([np.cos(heading), np.sin(heading)])
    normal = np.array([-direction[1], direction[0]])
    step = speed * 0.55
    sides = 1 - 2 * (np.arange(n) % 2)
    feet = np.array(
        [direction * step * (i + 1) + normal * 0.1 * sides[i] for i in range(n)]
    ) + rng.normal(0.0, 0.05, (n, 2))
    velocity = np.concatenate([direction * speed + rng.normal(0, 0.2, 2), [rng.uniform(-0.8, 0.8)]])
    position = np.array([0.0, 0.0, floors[0] + td[0] + rng.uniform(0.02, 0.12)])
    if phase == "stance":  # a touch-down state: at touch-down height, descending
        position[2] = floors[0] + td[0]
        velocity[2] = -rng.uniform(0.6, 1.5)
    return {
        "com_position": position,
        "com_velocity": velocity,
        "phase": phase,
        "time_in_phase": 0.05,
        "floor_heights": floors,
        "stance_times": stance,
        "apex_heights": apex,
        "touchdown_heights": td,
        "desired_footholds": feet,
    }


def mean_intersection(horizontal, z_coeffs, floor, stance_time):
    """Mean and mean-square deviation of the force-line/floor intersection (6.21), by
    Gauss–Legendre quadrature of the direct formula (independent of the exact integrals)."""
    t = NODES01 * stance_time
    k = np.arange(6)
    rows0 = t[:, None] ** k
    rows2 = np.where(k >= 2, k * (k - 1) * t[:, None] ** np.maximum(k - 2, 0), 0.0)
    z = rows0 @ z_coeffs
    zdd = rows2 @ z_coeffs + G
    x = np.atleast_2d(horizontal) @ rows0.T
    xdd = np.atleast_2d(horizontal) @ rows2.T
    x_int = x - xdd / zdd * (z - floor)
    mean = x_int @ WEIGHTS01
    ms = ((x_int - mean[:, None]) ** 2) @ WEIGHTS01
    return mean, ms


def poly(coeffs, t, d=0):
    """Evaluate ascending coefficients (..., 6) at scalar t (derivative d) with numpy.polynomial."""
    c = np.asarray(coeffs)
    out = np.empty(c.shape[:-1])
    for idx in np.ndindex(out.shape):
        p = np.polynomial.Polynomial(c[idx])
        out[idx] = p.deriv(d)(t) if d else p(t)
    return out


def rk4_point_mass(state, duration, acceleration, steps=300):
    """Integrate ``ẍ = acceleration(t)`` over ``duration`` [s] from ``state = [x; ẋ]`` (6)
    with ``steps`` classical Runge–Kutta steps."""
    h = duration / steps

    def f(t, s):
        return np.concatenate([s[3:], acceleration(t)])

    t = 0.0
    for _ in range(steps):
        k1 = f(t, state)
        k2 = f(t + h / 2, state + h / 2 * k1)
        k3 = f(t + h / 2, state + h / 2 * k2)
        k4 = f(t + h, state + h * k3)
        state = state + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += h
    return state


def null_direction(T, Tf):
    """Coefficient direction (6,) of a stance polynomial that keeps all five horizontal
    boundary conditions (6.18) fixed (stance time ``T``, flight time ``Tf`` [s])."""
    k = np.arange(6)
    rows = np.array(
        [
            np.where(k == 0, 1.0, 0.0),
            np.where(k == 1, 1.0, 0.0),
            np.where(k == 2, 2.0, 0.0),
            np.where(k >= 2, k * (k - 1) * T ** np.maximum(k - 2, 0), 0.0),
            T**k + Tf * np.where(k >= 1, k * T ** np.maximum(k - 1, 0), 0.0),
        ]
    )
    return np.linalg.svd(rows)[2][-1]


@pytest.fixture
def bid():
    """Helpers for the running tests."""
    return SimpleNamespace(make_case=make_case, mean_intersection=mean_intersection, poly=poly, G=G,
                           null_direction=null_direction, rk4_point_mass=rk4_point_mass)
