"""The compiled QP kernels against the numpy expressions of the same formulas."""

import numpy as np
import pytest
from wbc_helpers import perturbed_state, weight_force

from loco_drake.tools.aca import aca_bounds
from loco_drake.wbc import kernels
from loco_drake.wbc.controller import NO_RESIDUAL, TASK_ROWS
from loco_drake.wbc.inputs import ControllerInputs

TOL = 1e-9


def _spd(rng, n):
    A = rng.normal(size=(n, n))
    return A @ A.T + n * np.eye(n)


def test_cholesky_solve_matches_numpy_and_detects_indefinite():
    rng = np.random.default_rng(0)
    M, rhs = _spd(rng, 28), rng.normal(size=(28, 55))
    L, X = np.zeros((28, 28)), np.zeros((28, 55))
    assert kernels.cholesky_solve(M, rhs, L, X)
    np.testing.assert_allclose(X, np.linalg.solve(M, rhs), atol=1e-11)
    np.testing.assert_allclose(np.tril(L) @ np.tril(L).T, M, atol=1e-10)
    M[3, 3] = -1.0
    assert not kernels.cholesky_solve(M, rhs, L, X)
    M[3, 3] = np.nan
    assert not kernels.cholesky_solve(M, rhs, L, X)


def test_weighted_normal_equations():
    rng = np.random.default_rng(1)
    D, d, w, lam = rng.normal(size=(44, 54)), rng.normal(size=44), rng.random(44), rng.random(54)
    H, f = np.zeros((54, 54)), np.zeros(54)
    kernels.weighted_normal_equations(D, d, w, lam, H, f, np.zeros((54, 44)), np.zeros((54, 44)))
    np.testing.assert_allclose(H, D.T @ np.diag(w) @ D + np.diag(lam), atol=TOL)
    np.testing.assert_allclose(f, -D.T @ (w * d), atol=TOL)


def test_jacobi_scaling():
    rng = np.random.default_rng(2)
    n, m = 10, 4
    H, f = _spd(rng, n) * rng.uniform(1e-3, 1e3, n), rng.normal(size=n)
    H = 0.5 * (H + H.T)
    A, lower, upper = rng.normal(size=(m, n)), -rng.random(m), rng.random(m)
    lb, ub = -rng.random(n), rng.random(n)
    free = np.arange(n)
    Hs, As, fs, s = np.empty((n, n)), np.empty((m, n)), np.empty(n), np.empty(n)
    bu, bl = np.empty(n + m), np.empty(n + m)
    kernels.jacobi_scale_qp(H, f, A, lower, upper, lb, ub, free, Hs, fs, As, bu, bl, s)
    S = np.diag(1.0 / np.sqrt(np.diag(H)))
    np.testing.assert_allclose(Hs, S @ H @ S, atol=TOL)
    np.testing.assert_allclose(np.diag(Hs), 1.0, atol=TOL)
    np.testing.assert_allclose(fs, S @ f, atol=TOL)
    r = np.linalg.norm(A @ S, axis=1)
    np.testing.assert_allclose(As, (A @ S) / r[:, None], atol=TOL)
    np.testing.assert_allclose(bu, np.concatenate((ub / np.diag(S), upper / r)), atol=TOL)
    np.testing.assert_allclose(bl, np.concatenate((lb / np.diag(S), lower / r)), atol=TOL)


def test_fixed_variables_are_eliminated():
    """With x_X fixed by lb = ub the reduced problem is the QP in x_F with the fixed part
    moved into the linear term and the row bounds."""
    rng = np.random.default_rng(5)
    n, m = 8, 3
    H, f = _spd(rng, n), rng.normal(size=n)
    A, lower, upper = rng.normal(size=(m, n)), -rng.random(m), rng.random(m)
    lb, ub = -rng.random(n), rng.random(n)
    X = np.array([1, 4, 5])
    lb[X] = ub[X] = [0.3, 0.0, -0.2]
    F = np.setdiff1d(np.arange(n), X)
    k = F.size
    Hs, As, fs, s = np.empty((k, k)), np.empty((m, k)), np.empty(k), np.empty(k)
    bu, bl = np.empty(k + m), np.empty(k + m)
    kernels.jacobi_scale_qp(H, f, A, lower, upper, lb, ub, F, Hs, fs, As, bu, bl, s)
    S = np.diag(1.0 / np.sqrt(np.diag(H)[F]))
    np.testing.assert_allclose(Hs, S @ H[np.ix_(F, F)] @ S, atol=TOL)
    np.testing.assert_allclose(fs, S @ (f[F] + H[np.ix_(F, X)] @ lb[X]), atol=TOL)
    r = np.linalg.norm(A[:, F] @ S, axis=1)
    np.testing.assert_allclose(As, (A[:, F] @ S) / r[:, None], atol=TOL)
    shift = A[:, X] @ lb[X]
    np.testing.assert_allclose(bu[k:], (upper - shift) / r, atol=TOL)
    np.testing.assert_allclose(bl[k:], (lower - shift) / r, atol=TOL)
    np.testing.assert_allclose(bu[:k], ub[F] / np.diag(S), atol=TOL)


def test_daqp_solution_unscales_and_sets_the_active_set():
    """``x[free] = s xs`` with the fixed variables at ``lb``; the sense flags of the full
    problem are 1 for an active constraint, 3 for one active at its upper bound (negative
    multiplier) and 0 otherwise, fixed variables included; a NaN is reported."""
    rng = np.random.default_rng(6)
    n, m = 7, 3
    lb = rng.normal(size=n)
    free = np.array([0, 2, 3, 6])
    sense_index = np.concatenate((free, n + np.arange(m)))
    k = free.size
    xs, s = rng.normal(size=k), rng.random(k) + 0.5
    lam = np.array([0.0, 2.0, -1.0, 0.0, 0.0, -3.0, 0.5])  # k box rows, then m rows
    x, sense = np.empty(n), np.full(n + m, 7, dtype=np.int32)
    assert kernels.daqp_solution(xs, lam, s, lb, free, sense_index, x, sense)
    expected = lb.copy()
    expected[free] = xs * s
    np.testing.assert_array_equal(x, expected)
    flags = np.zeros(n + m, dtype=np.int32)
    flags[sense_index] = (lam != 0.0) * 1 + (lam < 0.0) * 2
    np.testing.assert_array_equal(sense, flags)
    xs[1] = np.nan
    assert not kernels.daqp_solution(xs, lam, s, lb, free, sense_index, x, sense)


@pytest.mark.parametrize("contact", [(1, 1), (0, 1)])
def test_assembly_matches_numpy_formulas(wbc, contact):
    """``D, d, H, f`` and the ACA rows of one tick equal (4.7), (4.11)-(4.13), (4.21),
    (4.24), (4.26)-(4.27), (4.30) and (3.9)-(3.13) written with numpy."""
    rng = np.random.default_rng(3)
    q, v = perturbed_state(wbc, rng)
    F = weight_force(wbc) + rng.normal(0.0, 30.0, 3)
    assert wbc.assemble(ControllerInputs(q, v, contact, F))
    m, lay, cfg = wbc.model, wbc.layout, wbc.config
    na, nu = lay.num_torques, lay.size
    Jc = [m.corner_jacobians[k].T @ wbc.E for k in range(2)]
    X = np.linalg.solve(m.M, np.hstack((m.B, Jc[0], Jc[1], -m.bias[:, None])))
    Q, vdot0 = X[:, :nu], X[:, nu]
    np.testing.assert_allclose(wbc.Q, Q, atol=1e-8)
    np.testing.assert_allclose(wbc.vdot0, vdot0, atol=1e-8)
    # CoM rows: the wrench of each unit edge force about the CoM.
    corners = m.corner_positions.reshape(-1, 3)
    edges = np.tile(wbc.edges, (1, corners.shape[0]))
    levers = np.repeat(corners - m.com, wbc.edges.shape[1], axis=0)
    np.testing.assert_allclose(wbc.D[0:3, na:], np.cross(levers, edges.T).T, atol=TOL)
    np.testing.assert_allclose(wbc.D[3:6, na:], edges, atol=TOL)
    np.testing.assert_allclose(wbc.d[0:3], -cfg.angular_momentum_gain * m.angular_momentum,
                               atol=TOL)
    np.testing.assert_allclose(wbc.d[3:6], F, atol=TOL)
    rows = TASK_ROWS["left_foot"].start, TASK_ROWS["torso"].stop
    J = m.task_jacobian
    np.testing.assert_allclose(wbc.D[rows[0]:rows[1]], J @ Q, atol=1e-8)
    np.testing.assert_allclose(wbc.d[rows[0]:rows[1]], wbc._a15 - J @ vdot0 - m.task_bias,
                               atol=1e-8)
    kp, kd = wbc._gains_posture
    qa, va = m.q[m.q_index], m.v[m.v_index]
    np.testing.assert_allclose(wbc.D[21:], Q[m.v_index], atol=1e-8)
    np.testing.assert_allclose(
        wbc.d[21:], -kp * (qa - wbc.posture_reference) - kd * va - vdot0[m.v_index], atol=1e-8)
    WD = wbc.w[:, None] * wbc.D
    np.testing.assert_allclose(wbc.H, wbc.D.T @ WD + np.diag(wbc.damping), rtol=1e-10,
                               atol=1e-8)
    np.testing.assert_allclose(wbc.f, -wbc.d @ WD, rtol=1e-10, atol=1e-8)
    lower, upper = aca_bounds(qa, va, m.q_lower, m.q_upper, m.v_max, cfg.aca)
    scale = 1.0 / np.linalg.norm(Q[m.v_index], axis=1)
    np.testing.assert_allclose(wbc.limit_rows, Q[m.v_index] * scale[:, None], atol=1e-8)
    np.testing.assert_allclose(wbc.limit_lower, (lower - vdot0[m.v_index]) * scale, atol=1e-6)
    np.testing.assert_allclose(wbc.limit_upper, (upper - vdot0[m.v_index]) * scale, atol=1e-6)


def test_non_finite_state_is_a_counted_failure(wbc):
    """A NaN state makes the tick fail (fallback torques, counted), not raise."""
    rng = np.random.default_rng(4)
    q, v = perturbed_state(wbc, rng)
    failures = wbc.failures
    q[wbc.model.q_index[3]] = np.nan
    sol = wbc.compute(ControllerInputs(q, v, (1, 1), weight_force(wbc)))
    assert not sol.success
    assert wbc.failures == failures + 1
    assert np.all(np.isfinite(sol.torques))
    assert (sol.task_residuals == NO_RESIDUAL).all()  # no solution: nothing to measure


def test_task_residual_norms_match_numpy():
    """The rows r = D u - d and their group norms: CoM torque 0-2, force 3-5, the feet's
    linear rows 9-11 and 15-17, torso 18-20, and the posture rows' root mean square."""
    rng = np.random.default_rng(5)
    D, d, u = rng.normal(size=(43, 54)), rng.normal(size=43), rng.normal(size=54)
    r, out = np.zeros(43), np.zeros(6)
    kernels.task_residual_norms(D, d, u, r, out)
    e = D @ u - d
    np.testing.assert_allclose(r, e, atol=TOL)
    expected = [np.linalg.norm(e[0:3]), np.linalg.norm(e[3:6]), np.linalg.norm(e[9:12]),
                np.linalg.norm(e[15:18]), np.linalg.norm(e[18:21]), np.sqrt(np.mean(e[21:] ** 2))]
    np.testing.assert_allclose(out, expected, atol=TOL)
