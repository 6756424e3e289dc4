"""2D Capture Point basics (5.2)–(5.19) against numerical integration of the LIP."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from loco_drake.errors import ConfigError
from loco_drake.walking.lip import (
    capture_point,
    cp_backward_iteration,
    cp_control,
    cp_evolution,
    cp_velocity,
    lip_omega,
    lip_state_at,
)

OMEGA = lip_omega(0.8)


def integrate_lip(x0, xd0, zmp_of_t, t_span, t_eval=None):
    """Integrate ẍ = ω²(x - p(t)) (5.3) with tight tolerances; returns (x, ẋ) at t_eval."""
    d = len(x0)
    sol = solve_ivp(
        lambda t, y: np.concatenate([y[d:], OMEGA**2 * (y[:d] - zmp_of_t(t, y))]),
        t_span,
        np.concatenate([x0, xd0]),
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        t_eval=t_eval,
    )
    return sol.y[:d].T, sol.y[d:].T


def test_state_and_cp_evolution_match_integration():
    """Closed-form LIP state (5.7) and CP evolution (5.14) equal integration over a fixed ZMP."""
    x0, xd0, p = np.array([0.02, -0.01]), np.array([0.3, 0.1]), np.array([0.05, 0.0])
    ts = np.linspace(0, 0.7, 8)
    xs, xds = integrate_lip(x0, xd0, lambda t, y: p, (0, 0.7), ts)
    for t, x, xd in zip(ts, xs, xds):
        xc, xdc = lip_state_at(x0, xd0, p, OMEGA, t)
        np.testing.assert_allclose(xc, x, atol=1e-9)
        np.testing.assert_allclose(xdc, xd, atol=1e-9)
    cp = capture_point(xs, xds, OMEGA)
    np.testing.assert_allclose(
        cp, cp_evolution(capture_point(x0, xd0, OMEGA), p, OMEGA, ts), atol=1e-9
    )


def test_cp_brings_lip_to_rest():
    """Putting the ZMP on the Capture Point (5.9) makes the CoM converge to it at rest."""
    x0, xd0 = np.array([0.0, 0.0]), np.array([0.4, -0.2])
    p = capture_point(x0, xd0, OMEGA)
    x, xd = lip_state_at(x0, xd0, p, OMEGA, 5.0)
    np.testing.assert_allclose(x, p, atol=1e-5)
    np.testing.assert_allclose(xd, 0.0, atol=1e-5)
    np.testing.assert_allclose(cp_velocity(p, p, OMEGA), 0.0)


def test_backward_iteration_plan_is_followed_by_the_lip():
    """Starting on ξ_ini,0, the integrated LIP over the planned ZMPs hits every ξ_end,i."""
    zmps = np.array([[0.0, 0.0], [0.2, 0.1], [0.4, -0.1], [0.6, 0.1], [0.7, 0.0]])
    T = np.array([0.5, 0.4, 0.6, 0.5])
    xi_ini, xi_end = cp_backward_iteration(zmps, T, OMEGA)
    np.testing.assert_allclose(xi_end[:-1], xi_ini[1:])
    np.testing.assert_allclose(xi_end[-1], zmps[-1])
    x, xd = np.array([0.0, 0.02]), None
    xd = (xi_ini[0] - x) * OMEGA  # CoM state with ξ = ξ_ini,0
    for i, Ti in enumerate(T):
        xs, xds = integrate_lip(x, xd, lambda t, y, i=i: zmps[i], (0, Ti))
        x, xd = xs[-1], xds[-1]
        np.testing.assert_allclose(capture_point(x, xd, OMEGA), xi_end[i], atol=1e-7)


def test_cp_control_gives_exponential_error_decay():
    """With p_des of (5.19) the integrated CP error decays as e^{-k t} (5.18), within 1e-7."""
    zmps = np.array([[0.0, 0.0], [0.25, 0.1], [0.5, -0.1], [0.6, 0.0]])
    T = np.array([0.5, 0.5, 0.5])
    xi_ini, _ = cp_backward_iteration(zmps, T, OMEGA)
    k = 4.0

    def reference(t):
        i = min(int(t // 0.5), 2)
        return cp_evolution(xi_ini[i], zmps[i], OMEGA, t - 0.5 * i), zmps[i]

    def zmp_des(t, y):
        xi_ref, p_ref = reference(t)
        return cp_control(capture_point(y[:2], y[2:], OMEGA), xi_ref, p_ref, k, OMEGA)

    err0 = np.array([0.03, -0.02])
    x0 = np.zeros(2)
    xd0 = (xi_ini[0] + err0 - x0) * OMEGA
    ts = np.linspace(0, 1.4, 8)
    xs, xds = integrate_lip(x0, xd0, zmp_des, (0, 1.4), ts)
    for t, x, xd in zip(ts, xs, xds):
        err = capture_point(x, xd, OMEGA) - reference(t)[0]
        np.testing.assert_allclose(err, err0 * np.exp(-k * t), atol=1e-7)


def test_bad_inputs():
    """Too few ZMPs, wrong step-time count, non-positive times and gains are rejected."""
    with pytest.raises(ConfigError, match="zmps"):
        cp_backward_iteration(np.zeros((1, 2)), [], OMEGA)
    with pytest.raises(ConfigError, match="step_times"):
        cp_backward_iteration(np.zeros((3, 2)), [0.5], OMEGA)
    with pytest.raises(ConfigError, match=r"step_times\[1\]"):
        cp_backward_iteration(np.zeros((3, 2)), [0.5, 0.0], OMEGA)
    with pytest.raises(ConfigError, match="k=-1"):
        cp_control([0, 0], [0, 0], [0, 0], -1, OMEGA)
    with pytest.raises(ConfigError, match="com_height"):
        lip_omega(0.0)
