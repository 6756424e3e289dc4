"""Momentum-based disturbance observer (5.75)–(5.76) on an integrated point mass."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from loco_drake.errors import ConfigError
from loco_drake.walking.observer import DisturbanceObserver, DisturbanceObserverParams

M, G = 60.0, 9.81
G_VEC = np.array([0.0, 0.0, -G])


def run(params, f_perturb_fn, t_end):
    """Point mass under a ZOH PD leg force (known) and an unknown force, integrated exactly."""
    obs = DisturbanceObserver(params)
    x, xd = np.array([0.0, 0.0, 0.8]), np.array([0.1, 0.0, 0.0])
    p_hat = obs.initial_state(xd)
    ts, estimates = [], []
    for k in range(round(t_end / params.dt)):
        t = k * params.dt
        f_leg = -400.0 * (x - [0, 0, 0.8]) - 80.0 * xd - M * G_VEC
        f_known = f_leg + M * G_VEC
        p_hat, f_hat = obs.update(p_hat, xd, f_known)
        ts.append(t)
        estimates.append(f_hat)
        sol = solve_ivp(
            lambda s, y, f_leg=f_leg, t=t: np.concatenate(
                [y[3:], (f_leg + f_perturb_fn(t + s)) / M + G_VEC]
            ),
            (0, params.dt),
            np.concatenate([x, xd]),
            rtol=1e-10,
            atol=1e-12,
        )
        x, xd = sol.y[:3, -1], sol.y[3:, -1]
    return np.array(ts), np.array(estimates)


def test_estimate_is_a_first_order_lag_of_time_constant_one_over_k_f():
    """For a constant unknown force F̂(1/k_F) ≈ (1-e⁻¹)F and the fitted lag is 1/k_F (2 %)."""
    params = DisturbanceObserverParams(mass=M, k_F=10.0, dt=1e-3)
    f_p = np.array([58.86, -20.0, 5.0])
    ts, est = run(params, lambda t: f_p, 0.5)
    k_tc = round(params.time_constant / params.dt)
    np.testing.assert_allclose(est[k_tc], (1 - math.exp(-1)) * f_p, rtol=0.02)
    # Fit log(1 - F̂/F) = -t/τ over the first three time constants (x axis).
    sel = slice(1, 3 * k_tc)
    tau_fit = -1.0 / np.polyfit(ts[sel], np.log(1 - est[sel, 0] / f_p[0]), 1)[0]
    assert abs(tau_fit - params.time_constant) < 0.02 * params.time_constant
    np.testing.assert_allclose(est[-1], f_p, rtol=1e-2)


def test_clamp_limits_the_output_without_wind_up():
    """‖F̂‖ never exceeds force_limit; after the force stops the estimate decays like 1/k_F."""
    params = DisturbanceObserverParams(mass=M, k_F=20.0, dt=1e-3, force_limit=30.0)
    ts, est = run(params, lambda t: np.array([100.0, 0, 0]) if t < 0.5 else np.zeros(3), 0.8)
    norms = np.linalg.norm(est, axis=1)
    assert norms.max() <= 30.0 + 1e-9
    assert norms[ts < 0.5][-1] == pytest.approx(30.0)
    # Unclamped internal estimate ≈ 100 N at t = 0.5 s; 0.2 s = 4 time constants later
    # it is 100 e^{-4} ≈ 1.8 N: wind-up would keep it at the limit much longer.
    k = round(0.7 / params.dt)
    assert norms[k] < 100 * math.exp(-4) * 1.1 + 0.5


def test_params_are_validated():
    """Non-positive mass, gain, step or limit and k_F·dt > 1 are rejected by name."""
    for field, kwargs in [
        ("mass", {"mass": 0.0, "k_F": 1.0, "dt": 1e-3}),
        ("k_F", {"mass": M, "k_F": -1.0, "dt": 1e-3}),
        ("dt", {"mass": M, "k_F": 1.0, "dt": 0.0}),
        ("force_limit", {"mass": M, "k_F": 1.0, "dt": 1e-3, "force_limit": 0.0}),
        ("force_limit", {"mass": M, "k_F": 1.0, "dt": 1e-3, "force_limit": float("nan")}),
        ("k_F", {"mass": M, "k_F": 200.0, "dt": 0.01}),
    ]:
        with pytest.raises(ConfigError, match=field):
            DisturbanceObserverParams(**kwargs)
    with pytest.raises(ConfigError, match="params"):
        DisturbanceObserver({"mass": M})


def _measured_run(timing, f_p, impacts, steps=600, dt=1e-3, k_F=20.0):
    """A discrete point mass whose momentum changes by the step's force (as in a discrete
    simulator) and whose known force is reported *after* the step; ``impacts`` maps a step
    index to a one-step known force spike [N].  Returns the estimates F̂_k (k, 3)."""
    params = DisturbanceObserverParams(mass=M, k_F=k_F, dt=dt)
    obs = DisturbanceObserver(params)
    xd = np.array([0.3, 0.0, 0.0])
    known_last = M * G_VEC * 0.0  # support + gravity of the step that just ended
    state = (obs.initial_state(xd) - (known_last * dt if timing == "last" else 0.0)).tolist()
    step = obs.step_measured if timing == "last" else obs.step
    out = []
    for k in range(steps):
        state, f_hat = step(state, xd.tolist(), known_last.tolist())
        out.append(f_hat)
        support = -M * G_VEC + impacts.get(k, np.zeros(3))
        known_last = support + M * G_VEC  # the force the coming step applies, known after it
        xd = xd + dt * (known_last + f_p) / M
    return np.array(out)


def test_measured_known_force_keeps_impacts_out_of_the_estimate():
    """With the known force reported after the step that applied it (a simulator's contact
    force), ``step_measured`` integrates it in its own interval: one-step impact spikes of
    3 kN leave the estimate of a constant 60 N perturbation on its first-order lag
    (< 1e-9 N apart from a spike-free run), while adding the same measurement with
    :meth:`step` puts a k_F Δt F_spike error (~60 N) on the estimate at the impact."""
    f_p = np.array([0.0, 60.0, 0.0])
    spikes = {300: np.array([0.0, 0.0, 3000.0]), 450: np.array([500.0, 0.0, 3000.0])}
    clean = _measured_run("last", f_p, {})
    with_spikes = _measured_run("last", f_p, spikes)
    np.testing.assert_allclose(with_spikes, clean, atol=1e-9)
    lag = 1.0 - (1.0 - 20.0 * 1e-3) ** np.arange(600)  # F̂_0 = 0: no step yet
    np.testing.assert_allclose(clean[:, 1], 60.0 * lag, atol=1e-6)
    late = _measured_run("next", f_p, spikes)
    assert np.max(np.abs(late[:, 2])) > 50.0
