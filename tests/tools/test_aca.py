"""Tests of the asymptotic constraint attractors (3.9)-(3.13)."""

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.tools.aca import AcaConfig, aca_bounds, clip, feasible_acceleration

CONFIG = AcaConfig(position_eigenvalues=(-20.0, -30.0), velocity_eigenvalue=-50.0)
Q_MIN, Q_MAX, QD_MAX = -1.0, 1.5, 3.0
DT = 2e-4
#: Stated tolerance on limit crossing for exact constant-acceleration steps of 0.2 ms.
TOL = 1e-6


def _initial_states(rng, n):
    """Random states inside the invariant set of the module docstring."""
    lam = abs(CONFIG.fastest_position_eigenvalue)
    q = rng.uniform(Q_MIN, Q_MAX, n)
    qd_hi = np.minimum(QD_MAX, lam * (Q_MAX - q))
    qd_lo = np.maximum(-QD_MAX, -lam * (q - Q_MIN))
    qd = rng.uniform(qd_lo, qd_hi)
    q[:3], qd[:3] = [Q_MAX, Q_MIN, 0.0], [0.0, 0.0, QD_MAX]  # at the limits
    return q, qd


def _simulate(q, qd, desired, steps):
    worst_q, worst_qd = -np.inf, -np.inf
    for k in range(steps):
        lower, upper = aca_bounds(q, qd, Q_MIN, Q_MAX, QD_MAX, CONFIG, validate=False)
        qdd = clip(desired(k, q, qd), lower, upper)
        q = q + qd * DT + 0.5 * qdd * DT**2
        qd = qd + qdd * DT
        worst_q = np.maximum(worst_q, np.maximum(q - Q_MAX, Q_MIN - q))
        worst_qd = np.maximum(worst_qd, np.abs(qd) - QD_MAX)
    return q, qd, worst_q.max(), worst_qd.max()


def test_limits_never_crossed_under_aggressive_commands():
    """200 joints started inside the invariant set (some exactly at a limit) and driven by
    random ±500 rad/s² bang-bang plus a stiff PD to targets beyond the limits never cross
    a position limit or the speed limit by more than TOL = 1e-6 (0.6 s at 0.2 ms steps)."""
    rng = np.random.default_rng(0)
    n = 200
    q, qd = _initial_states(rng, n)
    targets = np.where(rng.random(n) < 0.5, Q_MAX + 1.0, Q_MIN - 1.0)
    signs = rng.choice([-1.0, 1.0], size=(60, n))

    def desired(k, q, qd):
        return 500.0 * signs[k // 100] + 400.0 * (targets - q) - 10.0 * qd

    _, _, worst_q, worst_qd = _simulate(q, qd, desired, 3000)
    assert worst_q < TOL, worst_q
    assert worst_qd < TOL, worst_qd


def test_pushed_joint_converges_to_the_limit():
    """A joint commanded a constant +100 rad/s² from rest ends at q_max (within 1e-4 rad after
    1 s; the speed-limited travel takes 0.5 s) at rest: the ACA lets it reach the limit."""
    q, qd, _, _ = _simulate(np.array([0.0]), np.array([0.0]), lambda k, q, qd: 100.0, 5000)
    assert abs(q[0] - Q_MAX) < 1e-4 and abs(qd[0]) < 1e-2


def test_commands_far_from_limits_pass_unchanged():
    """Mid-range at rest, moderate desired accelerations are returned unchanged (3.13)."""
    q = np.full(5, 0.25)
    qd = np.zeros(5)
    des = np.array([-20.0, -5.0, 0.0, 5.0, 20.0])
    np.testing.assert_array_equal(feasible_acceleration(des, q, qd, Q_MIN, Q_MAX, QD_MAX, CONFIG),
                                  des)


def test_bounds_formulas_and_consistency_outside_limits():
    """Bounds equal the max/min of the attractors (3.9)-(3.12) by hand; from states beyond
    the limits the returned box is still non-empty and (3.13) picks the lower bound."""
    q, qd = np.array([0.5]), np.array([1.0])
    lower, upper = aca_bounds(q, qd, Q_MIN, Q_MAX, QD_MAX, CONFIG)
    k, d, lv = 600.0, -50.0, -50.0
    assert lower[0] == pytest.approx(max(-k * (0.5 - Q_MIN) + d * 1.0, lv * (1.0 + QD_MAX)))
    assert upper[0] == pytest.approx(min(-k * (0.5 - Q_MAX) + d * 1.0, lv * (1.0 - QD_MAX)))
    rng = np.random.default_rng(3)
    q = rng.uniform(-5, 5, 1000)
    qd = rng.uniform(-20, 20, 1000)
    lower, upper = aca_bounds(q, qd, Q_MIN, Q_MAX, QD_MAX, CONFIG)
    assert np.all(lower <= upper)
    np.testing.assert_array_equal(clip(np.full(1000, 1e9), lower, upper), upper)
    np.testing.assert_array_equal(clip(np.full(1000, -1e9), lower, upper), lower)


@pytest.mark.parametrize(
    "kwargs",
    [{"position_eigenvalues": (-1.0, 1.0)}, {"position_eigenvalues": (-1.0,)},
     {"velocity_eigenvalue": 0.0}, {"position_eigenvalues": (-1.0, -1 + 1j)}],
)
def test_invalid_config_raises(kwargs):
    """Non-negative, complex or missing eigenvalues raise ConfigError."""
    with pytest.raises(ConfigError):
        AcaConfig(**kwargs)


def test_invalid_limits_raise():
    """q_min >= q_max, qd_max <= 0 and mismatched shapes raise ConfigError naming the field."""
    with pytest.raises(ConfigError, match="q_min"):
        aca_bounds([0.0], [0.0], 1.0, 1.0, 1.0)
    with pytest.raises(ConfigError, match="qd_max"):
        aca_bounds([0.0], [0.0], -1.0, 1.0, 0.0)
    with pytest.raises(ConfigError, match="qd"):
        aca_bounds([0.0, 0.0], [0.0], -1.0, 1.0, 1.0)
