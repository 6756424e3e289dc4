"""Helpers shared by the whole-body controller tests (imported as a top-level module)."""

import numpy as np


def perturbed_state(wbc, rng, scale=0.05):
    """Nominal posture with random joint offsets [rad] and small random velocities."""
    m = wbc.model
    q = m.q_nominal.copy()
    q[m.q_index] += rng.uniform(-scale, scale, m.num_actuators)
    q[m.q_index] = np.clip(q[m.q_index], m.q_lower + 0.05, m.q_upper - 0.05)
    v = rng.normal(0.0, 0.2, m.num_velocities)
    return q, v


def weight_force(wbc):
    """[N] the robot's weight as an upward force."""
    return np.array([0.0, 0.0, wbc.model.mass * wbc.model.gravity])
