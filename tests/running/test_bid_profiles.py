"""Tests of the flight prediction, stance profiles and focusing building blocks."""

import numpy as np
import pytest

from loco_drake.running.flight import (
    ballistic_state,
    predict_touchdown,
    safeguarded_touchdown_height,
    time_to_apex,
    time_to_touchdown,
)
from loco_drake.running.focusing import (
    focused_gains,
    intersection_basis,
    intersection_moments,
    intersection_statistics,
)
from loco_drake.running.preview import _centred_moments, horizontal_stance_maps, vertical_stance
from loco_drake.running.stance_profiles import (
    evaluate,
    horizontal_coefficients,
    horizontal_family,
    vertical_coefficients,
    vertical_free_parameter,
    vertical_takeoff_velocity,
)


def test_touchdown_time_reaches_touchdown_height():
    """The time of (6.6) brings the ballistic CoM (6.3) down to z_TD with ż < 0, and the
    apex time (6.5) zeroes ż."""
    rng = np.random.default_rng(10)
    z, zd = rng.uniform(0.9, 1.1, 50), rng.uniform(-1.0, 1.5, 50)
    z_td = z - rng.uniform(0.0, 0.1, 50)
    dt = time_to_touchdown(z, zd, z_td)
    np.testing.assert_allclose(z + zd * dt - 0.5 * 9.81 * dt**2, z_td, atol=1e-12)
    assert np.all(zd - 9.81 * dt <= 1e-12)
    np.testing.assert_allclose(zd - 9.81 * time_to_apex(zd), 0.0, atol=1e-12)
    dz, active = safeguarded_touchdown_height(1.0, -0.5, 0.0, 0.9, 0.02)
    assert not active and dz == 0.9
    pred = predict_touchdown(np.array([0.1, 0.2, 1.0]), np.array([1.0, -0.5, 0.4]), 0.0, 0.9, 0.02)
    pos, vel = ballistic_state(
        np.array([0.1, 0.2, 1.0]), np.array([1.0, -0.5, 0.4]), pred.time_to_touchdown
    )
    np.testing.assert_allclose([pred.position, pred.velocity], [pos, vel], atol=1e-12)
    assert pred.position[2] == pytest.approx(0.9, abs=1e-12)


def test_vertical_profile_meets_apex():
    """The vertical profile (6.10)/(6.17) satisfies the four rows of (6.9) and the apex (6.14)
    with an upward take-off; the vectorised and per-stance forms agree."""
    rng = np.random.default_rng(11)
    z_td, zd_td = rng.uniform(0.8, 1.0, 20), -rng.uniform(0.3, 1.5, 20)
    T, apex = rng.uniform(0.15, 0.4, 20), z_td + rng.uniform(0.03, 0.2, 20)
    u = vertical_takeoff_velocity(z_td, zd_td, T, apex)
    c = vertical_coefficients(z_td, zd_td, T, vertical_free_parameter(zd_td, T, u))
    for i in range(20):
        z_to, zd_to = evaluate(c[i], T[i], 0), evaluate(c[i], T[i], 1)
        assert zd_to == pytest.approx(u[i], abs=1e-12) and u[i] > 0
        assert z_to + zd_to**2 / (2 * 9.81) == pytest.approx(apex[i], abs=1e-12)
        np.testing.assert_allclose(evaluate(c[i], np.array([0.0, T[i]]), 2), -9.81, atol=1e-9)
        a, u_k, z_to_k = vertical_stance(z_td[i], zd_td[i], T[i], apex[i])
        assert (a, u_k, z_to_k) == pytest.approx((c[i, 4], u[i], z_to), abs=1e-12)


def _z_profile(rng):
    z_td, zd_td, T = rng.uniform(0.8, 1.0), -rng.uniform(0.3, 1.5), rng.uniform(0.15, 0.4)
    u = rng.uniform(0.5, 1.5)
    a = vertical_free_parameter(zd_td, T, u)
    return vertical_coefficients(z_td, zd_td, T, a), T


def test_closed_form_moments_match_polynomial_integrals():
    """The closed-form means and centred Gram entries of the per-tick kernel equal the
    coefficient-based exact integrals (6.27)–(6.34)."""
    rng = np.random.default_rng(12)
    for _ in range(20):
        zc, T = _z_profile(rng)
        floor = rng.uniform(-0.1, 0.1)
        mean, gram = intersection_moments(intersection_basis(zc, T, floor), T)
        a = zc[4]
        m4, m5, g01, g02, g11, g12, g22 = _centred_moments(
            T, (zc[0] - floor) / a, zc[1] / a, -0.5 * 9.81 / a
        )
        np.testing.assert_allclose(mean, [T / 2, m4, m5], rtol=1e-10, atol=1e-16)
        np.testing.assert_allclose(
            [gram[0, 1], gram[0, 2], gram[1, 1], gram[1, 2], gram[2, 2]],
            [g01, g02, g11, g12, g22],
            rtol=1e-8,
            atol=1e-18,
        )


def test_focused_family_member_is_the_vectorised_minimiser():
    """The per-stance focusing maps pick the member of the (6.18) family with the smallest
    exact mean-square deviation (vectorised focusing gains and a 1-D parabola fit agree), and
    the mapped foothold is that member's mean intersection."""
    rng = np.random.default_rng(13)
    for _ in range(10):
        zc, T = _z_profile(rng)
        floor, Tf = rng.uniform(-0.1, 0.1), rng.uniform(0.1, 0.4)
        x0, v0, x_next = rng.normal(), rng.normal(), rng.normal() + 1.0
        part, null = horizontal_family(x0, v0, x_next, T, Tf)
        betas = np.array([-1.0, 0.0, 1.0]) * 1e3
        _, ms = intersection_statistics(part + betas[:, None] * null, zc, T, floor)
        beta_star = -(ms[2] - ms[0]) / (2 * (ms[2] - 2 * ms[1] + ms[0])) * 1e3
        best = part + beta_star * null
        _, gram = intersection_moments(intersection_basis(zc, T, floor), T)
        gv, gr = focused_gains(T, Tf, gram)
        rest = x_next - x0 - v0 * (T + Tf)
        np.testing.assert_allclose(best[4:], gv * v0 + gr * rest, rtol=1e-7, atol=1e-9)
        maps = horizontal_stance_maps(zc[0], zc[1], zc[4], T, Tf, floor)
        foot, _ = intersection_statistics(best, zc, T, floor)
        p45 = np.array(maps.coef_position) * x0 + np.array(maps.coef_velocity) * v0
        p45 += np.array(maps.coef_foot) * foot
        np.testing.assert_allclose(p45, best[4:], rtol=1e-7, atol=1e-9)
        full = horizontal_coefficients(x0, v0, p45[0], p45[1], T)
        to = np.array(maps.state_map).reshape(2, 2) @ [x0, v0] + np.array(maps.foot_map) * foot
        np.testing.assert_allclose(to, [evaluate(full, T), evaluate(full, T, 1)], atol=1e-9)
