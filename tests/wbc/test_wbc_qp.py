"""Whole-body QP (4.30)-(4.31): constraints, contact forces, optimality, solver agreement."""

import dataclasses

import numpy as np
import pytest
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.solvers import MathematicalProgram
from wbc_helpers import perturbed_state, weight_force

from loco_drake.errors import ConfigError
from loco_drake.tools.pseudoinverse import damped_least_squares
from loco_drake.wbc.config import WbcConfig
from loco_drake.wbc.controller import TASK_RESIDUALS, TASK_ROWS, WholeBodyControl
from loco_drake.wbc.inputs import ControllerInputs
from loco_drake.wbc.references import foot_reference
from loco_drake.wbc.solvers import DaqpProgramSolver, DrakeProgramSolver
from loco_drake.wbc.tasks import contact_wrench_map, task_cost

BOUND_TOL = 1e-6


def _u(sol):
    return np.concatenate((sol.torques, sol.forces))


@pytest.mark.parametrize("contact", [(1, 1), (1, 0), (0, 1)])
def test_solution_satisfies_bounds_and_friction_cones(wbc, contact):
    """For seeded random states the optimal u respects the torque box and 0 <= p <= p_max,
    the ACA rows, puts zero force on a swing foot and corner forces inside the friction
    cone (|f_t| <= mu f_n), and the commanded torques are the QP's."""
    rng = np.random.default_rng(10)
    mu = wbc.robot.friction
    lay = wbc.layout
    for _ in range(4):
        q, v = perturbed_state(wbc, rng)
        sol = wbc.compute(ControllerInputs(q, v, contact, weight_force(wbc) + rng.normal(0, 20, 3)))
        assert sol.success
        u = _u(sol)
        assert np.all(u >= wbc.lb - BOUND_TOL) and np.all(u <= wbc.ub + BOUND_TOL)
        rows = wbc.limit_rows @ u
        assert np.all(rows >= wbc.limit_lower - BOUND_TOL)
        assert np.all(rows <= wbc.limit_upper + BOUND_TOL)
        for k in range(2):
            p = u[lay.foot_forces(k)]
            f = p.reshape(4, 4) @ wbc.edges.T
            if contact[k]:
                assert f[:, 2].sum() > 100.0
                assert np.all(np.hypot(f[:, 0], f[:, 1]) <= mu * f[:, 2] + 1e-9)
            else:
                np.testing.assert_allclose(p, 0.0, atol=BOUND_TOL)
                np.testing.assert_allclose(sol.foot_wrenches[k], 0.0, atol=1e-4)


def test_standing_wrench_and_accelerations_are_consistent(wbc):
    """At rest in the nominal posture with F_des = weight: the feet carry the weight, the
    stance feet do not accelerate (|J v̇ + J̇ v| small) and v̇ = Q u + v̇_0 holds."""
    m = wbc.model
    sol = wbc.compute(ControllerInputs(m.q_nominal, np.zeros(m.num_velocities), (1, 1),
                                       weight_force(wbc)))
    assert sol.success
    total = sol.foot_wrenches[:, 3:].sum(axis=0)
    np.testing.assert_allclose(total, weight_force(wbc), atol=0.5)
    vdot = wbc.Q @ _u(sol) + wbc.vdot0
    for k in range(2):
        a = m.sole_jacobians[k] @ vdot + m.sole_bias[k]
        assert np.abs(a).max() < 0.05


def test_single_task_equals_damped_least_squares(robot):
    """With only the CoM wrench task weighted (all others 0) and no bound active the QP
    solution is the damped least-squares solution (3.49) (DᵀWD + Λ)⁻¹ DᵀW d."""
    cfg = WbcConfig(stance_foot_weight=0.0, swing_foot_weight=0.0, torso_weight=0.0,
                    posture_weight=0.0, com_torque_weight=2.0, joint_limits=False)
    wbc = WholeBodyControl(robot, cfg)
    m = wbc.model
    rng = np.random.default_rng(3)
    q, v = perturbed_state(wbc, rng, 0.02)
    force = weight_force(wbc) + np.array([15.0, -10.0, 30.0])
    sol = wbc.compute(ControllerInputs(q, v, (1, 1), force))
    assert sol.success
    rows = TASK_ROWS["com"]
    D, d, w = wbc.D[rows], wbc.d[rows], wbc.w[rows]
    expected = damped_least_squares(D, d, w, wbc.damping)
    assert np.all(expected[wbc.layout.forces] > 1e-3)  # no bound active
    np.testing.assert_allclose(_u(sol), expected, rtol=1e-6, atol=1e-6)
    assert m.mass > 0


def test_contact_wrench_about_com_matches_drake(wbc):
    """The CoM wrench map A (4.12) applied to p equals Drake's: (a) the corner forces as
    SpatialForces shifted to the CoM, (b) the rate of spatial momentum about the CoM
    A_G M⁻¹ Σ Jᵀ f (computed at v = 0 without gravity from Drake's M and Jacobians)."""
    rng = np.random.default_rng(4)
    m = wbc.model
    q, _ = perturbed_state(wbc, rng)
    wbc.model.update(q, np.zeros(m.num_velocities))
    p = rng.random(wbc.layout.num_forces) * 20.0
    ours = contact_wrench_map(m.corner_positions.reshape(-1, 3), wbc.edges, m.com) @ p
    f = (p.reshape(-1, 4) @ wbc.edges.T)  # (8, 3) corner forces
    corners = m.corner_positions.reshape(-1, 3)
    shifted = sum((SpatialForce(np.zeros(3), fc).Shift(m.com - pc) for fc, pc in
                   zip(f, corners)), SpatialForce(np.zeros(3), np.zeros(3)))
    np.testing.assert_allclose(ours, shifted.get_coeffs(), rtol=1e-10, atol=1e-9)
    generalized = sum(m.corner_jacobians[k].T @ f[4 * k:4 * k + 4].ravel() for k in range(2))
    vdot = np.linalg.solve(m.M, generalized)
    plant, ctx = m.plant, m.plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    plant.SetVelocities(ctx, vdot)  # momentum is linear in v: A_G v̇
    rate = plant.CalcSpatialMomentumInWorldAboutPoint(ctx, m.com).get_coeffs()
    np.testing.assert_allclose(ours, rate, rtol=1e-8, atol=1e-6)


def test_assembled_com_rows_equal_the_wrench_map(wbc):
    """The CoM rows of the assembled D are [0 | A] with A the wrench map (4.12) about the
    CoM at the current state, and the diagnostics foot wrenches sum to A p."""
    rng = np.random.default_rng(6)
    q, v = perturbed_state(wbc, rng)
    sol = wbc.compute(ControllerInputs(q, v, (1, 1), weight_force(wbc)))
    m, na = wbc.model, wbc.layout.num_torques
    A = contact_wrench_map(m.corner_positions.reshape(-1, 3), wbc.edges, m.com)
    np.testing.assert_allclose(wbc.D[0:6, na:], A, atol=1e-12)
    np.testing.assert_allclose(wbc.D[0:6, :na], 0.0)
    about_com = A @ sol.forces
    total_force = sol.foot_wrenches[:, 3:].sum(axis=0)
    np.testing.assert_allclose(total_force, about_com[3:], atol=1e-9)
    shifted = sum(np.cross(m.sole_positions[k] - m.com, sol.foot_wrenches[k, 3:])
                  + sol.foot_wrenches[k, :3] for k in range(2))
    np.testing.assert_allclose(shifted, about_com[:3], atol=1e-8)


def test_hessian_is_the_sum_of_task_blocks_and_the_program_is_built_once(wbc):
    """H and f of the program equal Σ_i (D_iᵀ W_i D_i, -D_iᵀ W_i d_i) over the tasks plus the
    damping Λ (4.28), (4.30); after many ticks the program still holds exactly one cost,
    one linear constraint and one bounding box (the same binding objects)."""
    rng = np.random.default_rng(7)
    prog = wbc.qp.prog
    bindings = (wbc.qp.cost, wbc.qp.limits, wbc.qp.box)
    for _ in range(5):
        q, v = perturbed_state(wbc, rng)
        wbc.compute(ControllerInputs(q, v, (1, 0), weight_force(wbc)))
    rows = dict(TASK_ROWS, posture=slice(21, wbc.num_rows))
    H = np.diag(wbc.damping)
    f = np.zeros(wbc.layout.size)
    for r in rows.values():
        Hi, fi = task_cost(wbc.D[r], wbc.d[r], wbc.w[r])
        H, f = H + Hi, f + fi
    np.testing.assert_allclose(prog.quadratic_costs()[0].evaluator().Q(), H, rtol=1e-10,
                               atol=1e-8)
    np.testing.assert_allclose(prog.quadratic_costs()[0].evaluator().b(), f, rtol=1e-10,
                               atol=1e-8)
    assert len(prog.quadratic_costs()) == len(prog.linear_constraints()) == 1
    assert len(prog.bounding_box_constraints()) == 1 and prog.num_vars() == wbc.layout.size
    assert prog.quadratic_costs()[0].evaluator() is bindings[0].evaluator()
    assert prog.linear_constraints()[0].evaluator() is bindings[1].evaluator()
    assert prog.bounding_box_constraints()[0].evaluator() is bindings[2].evaluator()


def _recorded_qp(robot, solver="daqp"):
    """A controller whose program holds a QP recorded at a perturbed single-stance state."""
    wbc = WholeBodyControl(robot, WbcConfig(solver=solver))
    rng = np.random.default_rng(5)
    q, v = perturbed_state(wbc, rng)
    wbc.compute(ControllerInputs(q, v, (1, 0), weight_force(wbc) + np.array([20.0, 10.0, 0.0])))
    return wbc


def _violation(wbc, u):
    rows = wbc.limit_rows @ u
    return max(np.max(wbc.lb - u), np.max(u - wbc.ub), np.max(wbc.limit_lower - rows),
               np.max(rows - wbc.limit_upper), 0.0)


def test_daqp_osqp_clarabel_agree_on_a_recorded_qp(robot):
    """On the same program DAQP, OSQP and Clarabel all succeed, violate no constraint by
    more than 1e-8 (DAQP) / 1e-5 (first-order OSQP, interior-point Clarabel) and reach the same objective (relative gap < 1e-6); solutions agree."""
    wbc = _recorded_qp(robot)
    H, f = wbc.H.copy(), wbc.f.copy()
    results = {"daqp": DaqpProgramSolver(wbc.qp.prog).Solve(),
               "osqp": DrakeProgramSolver(wbc.qp.prog, "osqp").Solve(),
               "clarabel": DrakeProgramSolver(wbc.qp.prog, "clarabel").Solve()}
    obj = {}
    for name, r in results.items():
        assert r.success, (name, r.status)
        assert _violation(wbc, r.x) < (1e-8 if name == "daqp" else 1e-5), name
        obj[name] = 0.5 * r.x @ H @ r.x + f @ r.x
    scale = abs(obj["daqp"]) + 1.0
    for name in ("osqp", "clarabel"):
        assert abs(obj[name] - obj["daqp"]) / scale < 1e-6, (name, obj)
        np.testing.assert_allclose(results[name].x[:22], results["daqp"].x[:22], atol=0.05)
    assert obj["daqp"] <= min(obj.values()) + 1e-6 * scale


def test_daqp_warm_start_reaches_the_cold_solution(robot):
    """After solving a different QP, a warm-started DAQP solve returns the cold-start
    solution of the current QP."""
    wbc = _recorded_qp(robot)
    cold = DaqpProgramSolver(wbc.qp.prog, warm_start=False).Solve()
    warm_solver = DaqpProgramSolver(wbc.qp.prog)
    m = wbc.model
    state = (m.q.copy(), m.v.copy())
    wbc.compute(ControllerInputs(m.q_nominal, np.zeros(m.num_velocities), (1, 1),
                                 weight_force(wbc)))
    warm_solver.Solve()
    wbc.assemble(ControllerInputs(*state, (1, 0), weight_force(wbc) + np.array([20.0, 10.0, 0.0])))
    warm = warm_solver.Solve()
    assert cold.success and warm.success
    np.testing.assert_allclose(warm.x, cold.x, rtol=1e-7, atol=1e-7)


def test_infeasible_qp_falls_back_and_is_counted(robot):
    """A hip far beyond its limit and moving outward, with no foot in contact, makes the
    ACA rows demand more acceleration than the torques allow: the solve fails, the failure
    is counted and the last successful torques are returned."""
    wbc = WholeBodyControl(robot, WbcConfig())
    m = wbc.model
    good = wbc.compute(ControllerInputs(m.q_nominal, np.zeros(m.num_velocities), (1, 1),
                                        weight_force(wbc)))
    assert good.success
    q, v = m.q_nominal.copy(), np.zeros(m.num_velocities)
    hip = m.joint_names.index("left_hip_pitch")
    q[m.q_index[hip]] = m.q_upper[hip] + 0.5
    v[m.v_index[hip]] = 10.0
    bad = wbc.compute(ControllerInputs(q, v, (0, 0), weight_force(wbc)))
    assert not bad.success
    assert (wbc.solves, wbc.failures) == (2, 1)
    np.testing.assert_array_equal(bad.torques, good.torques)


def test_osqp_solver_path_gives_the_daqp_torques(robot):
    """The controller run with solver='osqp' commands the same torques as with DAQP."""
    a = _recorded_qp(robot, "daqp")
    b = _recorded_qp(robot, "osqp")
    assert a.solves == b.solves == 1 and a.failures == b.failures == 0
    ua = a.qp.solver.Solve().x
    ub = b.qp.solver.Solve().x
    np.testing.assert_allclose(ua[:22], ub[:22], atol=0.05)
    assert dataclasses.asdict(b.config)["solver"] == "osqp"


def test_daqp_handed_coefficients_are_the_programs(robot):
    """The controller's DAQP solve, handed the coefficients it wrote into the program,
    returns the solution of a DAQP solver reading the program's bindings, and the
    bindings hold those coefficients."""
    wbc = _recorded_qp(robot)
    qp = wbc.qp
    cost, box, rows = qp.cost.evaluator(), qp.box.evaluator(), qp.limits.evaluator()
    np.testing.assert_array_equal(cost.Q(), 0.5 * (wbc.H + wbc.H.T))
    np.testing.assert_array_equal(cost.b(), wbc.f)
    np.testing.assert_array_equal(box.lower_bound(), wbc.lb)
    np.testing.assert_array_equal(box.upper_bound(), wbc.ub)
    np.testing.assert_array_equal(rows.GetDenseA(), wbc.limit_rows)
    np.testing.assert_array_equal(rows.lower_bound(), wbc.limit_lower)
    handed = DaqpProgramSolver(qp.prog, warm_start=False).Solve(
        (wbc.H, wbc.f, wbc.lb, wbc.ub, wbc.limit_rows, wbc.limit_lower, wbc.limit_upper))
    read = DaqpProgramSolver(qp.prog, warm_start=False).Solve()
    assert handed.success and read.success
    np.testing.assert_allclose(handed.x, read.x, rtol=0, atol=1e-12)
    assert qp.solve().success
    # warm-started from the previous active set: the same optimum to DAQP's tolerances
    np.testing.assert_allclose(qp.solve().x, read.x, rtol=0, atol=1e-6)


def test_daqp_refuses_coefficients_for_a_general_program():
    """Handing coefficients to a solver of a program that is not of the single-binding
    form raises a ConfigError instead of solving something else."""
    prog = MathematicalProgram()
    x = prog.NewContinuousVariables(2)
    prog.AddQuadraticCost(np.eye(1), np.zeros(1), x[:1])
    prog.AddQuadraticCost(np.eye(1), np.zeros(1), x[1:])
    prog.AddBoundingBoxConstraint(-1.0, 1.0, x)
    solver = DaqpProgramSolver(prog)
    assert solver.Solve().success
    with pytest.raises(ConfigError, match="handed over"):
        solver.Solve((np.eye(2), np.zeros(2), -np.ones(2), np.ones(2), None, None, None))


def test_task_residuals_measure_the_missed_wrench_and_swing_acceleration(wbc):
    """In single support with a swing reference the QP cannot meet exactly, the residuals
    are the physical misses: the contact force and moment about the CoM (from the foot
    wrenches) against the CoM force asked for and the angular momentum law (4.10), and the
    swing sole's acceleration (Drake's forward dynamics of the solution, Drake's sole
    kinematics) against the PD law (4.16) on its reference."""
    rng = np.random.default_rng(11)
    q, v = perturbed_state(wbc, rng)
    m, cfg = wbc.model, wbc.config
    m.update(q, v)
    p_swing = m.sole_positions[1] + [0.05, 0.0, 0.04]
    feet = np.stack([foot_reference(m.sole_positions[0], m.sole_quaternions[0]),
                     foot_reference(p_swing, m.sole_quaternions[1], velocity=(0.3, 0.0, 0.2))])
    force = weight_force(wbc) + [30.0, -10.0, 50.0]
    L_ref = np.array([0.5, -0.3, 0.2])
    sol = wbc.compute(ControllerInputs(q, v, (1, 0), force, feet, None, L_ref))
    assert sol.success
    r = dict(zip(TASK_RESIDUALS, sol.task_residuals))
    wrench = sol.foot_wrenches
    total = wrench[:, 3:].sum(axis=0)
    moment = sum(np.cross(m.sole_positions[k] - m.com, wrench[k, 3:]) + wrench[k, :3]
                 for k in range(2))
    desired_moment = -cfg.angular_momentum_gain * (m.angular_momentum - L_ref)
    assert r["com_force_N"] == pytest.approx(np.linalg.norm(total - force), rel=1e-8, abs=1e-8)
    assert r["com_torque_Nm"] == pytest.approx(np.linalg.norm(moment - desired_moment),
                                               rel=1e-7, abs=1e-7)
    # the soles' accelerations under the solution, by Drake: M v̇ + C v = τ_g + B τ + Jᵀ f
    plant = m.plant
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    plant.SetVelocities(ctx, v)
    world = plant.world_frame()
    generalized = (plant.MakeActuationMatrix() @ sol.torques - plant.CalcBiasTerm(ctx)
                   + plant.CalcGravityGeneralizedForces(ctx))
    corners = np.asarray(wbc.robot.sole_corners).T
    for k, body in enumerate((wbc.robot.left_foot_body, wbc.robot.right_foot_body)):
        J_corners = plant.CalcJacobianTranslationalVelocity(
            ctx, JacobianWrtVariable.kV, plant.GetBodyByName(body).body_frame(), corners,
            world, world)
        generalized += J_corners.T @ (wbc.E @ _u(sol)[wbc.layout.foot_forces(k)])
    vdot = np.linalg.solve(plant.CalcMassMatrix(ctx), generalized)
    kp, kd = cfg.pd_gains(cfg.swing_eigenvalue)
    desired = {"left_foot_mps2": lambda p, w: np.zeros(3),  # stance: at rest (no damping)
               "right_foot_mps2": lambda p, w: -kp * (p - p_swing) - kd * (w - [0.3, 0.0, 0.2])}
    for name, sole in (("left_foot_mps2", wbc.robot.left_sole_frame),
                       ("right_foot_mps2", wbc.robot.right_sole_frame)):
        frame = plant.GetFrameByName(sole)
        J_sole = plant.CalcJacobianTranslationalVelocity(ctx, JacobianWrtVariable.kV, frame,
                                                         np.zeros(3), world, world)
        bias = plant.CalcBiasTranslationalAcceleration(ctx, JacobianWrtVariable.kV, frame,
                                                       np.zeros(3), world, world).ravel()
        miss = J_sole @ vdot + bias - desired[name](frame.CalcPoseInWorld(ctx).translation(),
                                                   J_sole @ v)
        assert r[name] == pytest.approx(np.linalg.norm(miss), rel=1e-6, abs=1e-6)
    # the weights (stance 1e4, swing 1e2) decide which foot gives way
    assert r["right_foot_mps2"] > 10.0 * r["left_foot_mps2"] > 0.0
