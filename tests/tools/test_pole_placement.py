"""Tests of pole placement (3.5)-(3.7)."""

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.tools.pole_placement import (
    companion_matrix,
    eigenvalues_from_gains,
    first_order_gain,
    gains_from_eigenvalues,
    pid_gains,
    second_order_gains,
    third_order_gains,
)


def _sorted(z):
    return np.sort_complex(np.asarray(z, dtype=complex))


@pytest.mark.parametrize(
    "eigs",
    [[-3.0], [-2.0, -5.0], [-4.0, -4.0], [-1 + 2j, -1 - 2j], [-1.0, -2.0, -7.0],
     [-3.0, -2 + 1j, -2 - 1j], [-1.0, -2.0, -3.0, -4.0, -5.0]],
)
def test_companion_eigenvalues_equal_requested(eigs):
    """eig(A(k(λ))) of the companion matrix (3.5) equals the requested eigenvalues to 1e-6."""
    k = gains_from_eigenvalues(eigs)
    assert k.dtype == float and k.shape == (len(eigs),)
    got = _sorted(np.linalg.eigvals(companion_matrix(k)))
    np.testing.assert_allclose(got, _sorted(eigs), atol=1e-6)
    np.testing.assert_allclose(eigenvalues_from_gains(k), _sorted(eigs), atol=1e-6)


def test_table_formulas():
    """Orders 1-3 reproduce the closed-form table of Sec. 3.2 to 1e-12."""
    l1, l2, l3 = -2.0, -3.0, -5.0
    assert abs(first_order_gain(l1) - l1) < 1e-12
    np.testing.assert_allclose(second_order_gains(l1, l2), [-l1 * l2, l1 + l2], rtol=1e-12)
    np.testing.assert_allclose(
        third_order_gains(l1, l2, l3),
        [l1 * l2 * l3, -(l1 * l2 + l1 * l3 + l2 * l3), l1 + l2 + l3],
        rtol=1e-12,
    )


def test_pid_closed_loop_converges_at_requested_rate():
    """A double integrator under the PID law with a constant disturbance, integrated with
    small steps, reaches zero error; the slowest eigenvalue -2 sets the decay (error < 1e-3
    after 6 s from 1 m, while the disturbance 1 m/s² is rejected by the integral term)."""
    g = pid_gains(-2.0, -3.0, -4.0)
    assert g.integral < 0 and g.proportional < 0 and g.derivative < 0
    dt, e, ed, ei = 1e-3, 1.0, 0.0, 0.0
    for _ in range(6000):
        edd = g.acceleration(ei, e, ed) + 1.0
        ei += e * dt
        ed += edd * dt
        e += ed * dt
    assert abs(e) < 1e-3


@pytest.mark.parametrize(
    "eigs",
    [[1.0], [-1.0, 0.5], [0.0, -1.0], [-1 + 1j, -2.0], [-1 + 1j, -1 + 1j], [np.nan], [], ["a"]],
)
def test_invalid_eigenvalues_raise(eigs):
    """Unstable or marginal eigenvalues, unpaired complex ones and non-numeric input raise."""
    with pytest.raises(ConfigError):
        gains_from_eigenvalues(eigs)
