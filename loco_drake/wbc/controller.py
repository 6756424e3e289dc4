"""Whole-body control kernel: model terms → task blocks → QP (4.31) → joint torques.

Each call of :meth:`WholeBodyControl.compute`

1. evaluates the controller-side model at ``(q, v)`` (:class:`ControllerModel`);
2. solves ``M [Q, v̇_0] = [[B, J_c,Lᵀ E, J_c,Rᵀ E], -n]`` (4.7), so ``v̇ = Q u + v̇_0``;
3. stacks the task rows ``D u ≈ d`` (CoM wrench 6, left/right foot 6 + 6, torso 3,
   posture n_act) with their weights, and sums the cost blocks (4.30) plus the damping
   ``Λ = diag(w_τ, …, w_p, …)`` (4.28): ``H = Dᵀ W D + Λ``, ``f = -Dᵀ W d``;
4. sets the box (torque limits, ``0 ≤ p ≤ p_max·contact``) and the ACA rows, and solves.

A failed solve (any non-optimal exit) is counted and answered by the fallback: the last
successful torques, or before any success the actuated part of the bias ``Bᵀ n`` clipped
to the limits (gravity compensation as if the base were fixed).

Inputs per foot (``foot_references``, 19 numbers, for the sole frame, world frame):
``[p (3) [m], ζ (4) wxyz, v (3) [m/s], ω (3) [rad/s], a (3) [m/s²], ω̇ (3) [rad/s²]]``.
Torso reference (7): ``[ζ (4) wxyz, ω (3) [rad/s]]``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.robots.config import RobotConfig
from loco_drake.tools.aca import aca_bounds
from loco_drake.tools.validation import as_finite_array
from loco_drake.wbc.config import WbcConfig
from loco_drake.wbc.layout import DecisionLayout, foot_force_basis, pyramid_edges
from loco_drake.wbc.model import ControllerModel
from loco_drake.wbc.orientation import fast_orientation_acceleration
from loco_drake.wbc.qp import WholeBodyQp
from loco_drake.wbc.tasks import (
    angular_momentum_torque,
    contact_wrench,
    contact_wrench_map,
    pd_acceleration,
)

_ZERO3 = (0.0, 0.0, 0.0)
FOOT_REFERENCE_SIZE = 19
TORSO_REFERENCE_SIZE = 7

#: Row slices of the stacked task matrix.
TASK_ROWS = {"com": slice(0, 6), "left_foot": slice(6, 12), "right_foot": slice(12, 18),
             "torso": slice(18, 21)}


def foot_reference(position, quaternion=(1.0, 0.0, 0.0, 0.0), velocity=(0.0, 0.0, 0.0),
                   angular_velocity=(0.0, 0.0, 0.0), acceleration=(0.0, 0.0, 0.0),
                   angular_acceleration=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Pack one foot's swing reference (19,) in the order documented in the module."""
    parts = [("position", position, 3), ("quaternion", quaternion, 4), ("velocity", velocity, 3),
             ("angular_velocity", angular_velocity, 3), ("acceleration", acceleration, 3),
             ("angular_acceleration", angular_acceleration, 3)]
    return np.concatenate([as_finite_array(n, v, (k,)) for n, v, k in parts])


@dataclass
class WbcSolution:
    """Result of one controller tick.

    Attributes:
        torques: [N m] actuator torques (actuator order) to command.
        forces: [N] force magnitudes ``p`` of the QP (zeros on failure).
        success: The QP was solved to optimality (False: fallback torques).
        status: Solver status code.
        solve_time_s: [s] time of the QP solve (reading data + solving).
        tick_time_s: [s] time of the whole tick (model, assembly, solve).
        foot_wrenches: (2, 6) contact wrench ``[τ; F]`` [N m, N] of each foot about its sole
            origin, world frame, from ``p``.
    """

    torques: np.ndarray
    forces: np.ndarray
    success: bool
    status: object
    solve_time_s: float
    tick_time_s: float
    foot_wrenches: np.ndarray = field(default_factory=lambda: np.zeros((2, 6)))


class WholeBodyControl:
    """The whole-body QP controller of chapter 4 for one robot.

    Args:
        robot: Robot description.
        config: QP weights, gains and solver.

    Raises:
        ConfigError: invalid robot names/limits/friction or config values.

    Holds one model Context and the QP: one caller at a time.  Statistics ``solves``,
    ``failures`` and the per-tick ``solve_times``/``tick_times`` [s] accumulate over calls.
    """

    def __init__(self, robot: RobotConfig, config: WbcConfig | None = None) -> None:
        self.config = config if config is not None else WbcConfig()
        self.config.validate()
        robot.validate()
        self.robot = robot
        self.model = m = ControllerModel(robot)
        self.layout = lay = DecisionLayout(m.num_actuators)
        self.edges = pyramid_edges(robot.friction * self.config.friction_margin)
        self.E = foot_force_basis(self.edges, lay.corners_per_foot)
        nv, nu, na = m.num_velocities, lay.size, m.num_actuators
        self.num_rows = 21 + na
        self.qp = WholeBodyQp(lay, na if self.config.joint_limits else 0, self.config.solver)
        self.posture_reference = m.q_nominal[m.q_index].copy()
        self._rhs = np.zeros((nv, nu + 1))
        self._rhs[:, :na] = m.B
        self._J15 = np.zeros((15, nv))
        self._bias15 = np.zeros(15)
        self._a15 = np.zeros(15)
        self.D = np.zeros((self.num_rows, nu))
        self.d = np.zeros(self.num_rows)
        self.w = np.zeros(self.num_rows)
        self.damping = np.concatenate((np.full(na, self.config.torque_damping_weight),
                                       np.full(lay.num_forces, self.config.force_damping_weight)))
        self.H = np.zeros((nu, nu))
        self.f = np.zeros(nu)
        self.lb = np.concatenate((-m.torque_limits, np.zeros(lay.num_forces)))
        self.ub = np.concatenate((m.torque_limits, np.zeros(lay.num_forces)))
        self.limit_rows = np.zeros((na, nu))
        self.limit_lower = np.zeros(na)
        self.limit_upper = np.zeros(na)
        self._gains_swing = self.config.pd_gains(self.config.swing_eigenvalue)
        self._gains_posture = self.config.pd_gains(self.config.posture_eigenvalue)
        self._quat_swing = self.config.quaternion_gains(self.config.swing_eigenvalue)
        self._quat_torso = self.config.quaternion_gains(self.config.torso_eigenvalue)
        self._aca = self.config.aca
        self._last_torques = None
        self.solves = 0
        self.failures = 0
        self.solve_times: list[float] = []
        self.tick_times: list[float] = []

    # ------------------------------------------------------------------ assembly
    def assemble(self, q, v, contact, com_force, foot_references=None, torso_reference=None,
                 angular_momentum_reference=None) -> None:
        """Evaluate the model and fill ``D, d, w, H, f``, the box and the ACA rows.

        Args:
            q, v: Plant positions and velocities (the controller model's order).
            contact: (2,) left/right foot in contact (truthy).
            com_force: (3,) desired external CoM force ``F_ext,des`` [N].
            foot_references: (2, 19) swing references (ignored for stance feet; None:
                hold the current pose).
            torso_reference: (7,) ``[ζ; ω]`` (None: upright with the mean yaw of the feet).
            angular_momentum_reference: (3,) ``L_ref`` [kg m²/s] (None: 0).
        """
        cfg, m, lay = self.config, self.model, self.layout
        com_force, foot_references, torso_reference, L_ref = _check_references(
            com_force, foot_references, torso_reference, angular_momentum_reference)
        m.update(q, v)
        na, nu = lay.num_torques, lay.size
        contact = np.asarray(contact, dtype=bool).reshape(2)
        rhs = self._rhs
        for k in range(2):
            rhs[:, lay.foot_forces(k)] = m.corner_jacobians[k].T @ self.E
        rhs[:, nu] = -m.bias
        X = np.linalg.solve(m.M, rhs)
        Q, vdot0 = X[:, :nu], X[:, nu]
        self.Q, self.vdot0 = Q, vdot0
        D, d, w = self.D, self.d, self.w
        # CoM wrench (4.11)-(4.13) with angular momentum regulation (4.10).
        D[0:6, :na] = 0.0
        D[0:6, na:] = contact_wrench_map(m.corner_positions.reshape(-1, 3), self.edges, m.com)
        d[0:3] = angular_momentum_torque(m.angular_momentum, L_ref, 0.0,
                                         cfg.angular_momentum_gain)
        d[3:6] = com_force
        w[0:3] = cfg.com_torque_weight
        w[3:6] = cfg.com_force_weight
        # Feet (4.21) and torso (4.24).
        J15, b15, a15 = self._J15, self._bias15, self._a15
        J15[0:12] = m.sole_jacobians.reshape(12, -1)
        J15[12:15] = m.torso_jacobian
        b15[0:12] = m.sole_bias.reshape(12)
        b15[12:15] = m.torso_bias
        for k in range(2):
            rows = slice(6 * k, 6 * k + 6)
            if contact[k]:
                a15[rows] = -cfg.stance_damping * m.sole_velocities[k]
                weight = cfg.stance_foot_weight
            else:
                a15[rows] = self._swing_acceleration(k, foot_references)
                weight = cfg.swing_foot_weight
            w[6 + rows.start:9 + rows.start] = weight * cfg.foot_angular_scale
            w[9 + rows.start:6 + rows.stop] = weight
        a15[12:15] = self._torso_acceleration(torso_reference)
        w[18:21] = cfg.torso_weight
        D[6:21] = J15 @ Q
        d[6:21] = a15 - J15 @ vdot0 - b15
        # Posture (4.26)-(4.27).
        kp, kd = self._gains_posture
        qdd_post = -kp * (m.q[m.q_index] - self.posture_reference) - kd * m.v[m.v_index]
        Qa = Q[m.v_index]
        D[21:] = Qa
        d[21:] = qdd_post - vdot0[m.v_index]
        w[21:] = cfg.posture_weight
        # Cost (4.30) and constraints (4.31).
        WD = w[:, None] * D
        np.matmul(D.T, WD, out=self.H)
        self.H[np.diag_indices(nu)] += self.damping
        np.matmul(WD.T, d, out=self.f)
        np.negative(self.f, out=self.f)
        for k in range(2):
            self.ub[lay.foot_forces(k)] = cfg.max_force if contact[k] else 0.0
        if cfg.joint_limits:
            lower, upper = aca_bounds(m.q[m.q_index], m.v[m.v_index], m.q_lower, m.q_upper,
                                      m.v_max, self._aca, validate=False)
            # Rows normalised to unit length (the same constraint, better conditioned).
            scale = 1.0 / np.sqrt(np.einsum("ij,ij->i", Qa, Qa))
            self.limit_rows = Qa * scale[:, None]
            self.limit_lower[:] = (lower - vdot0[m.v_index]) * scale
            self.limit_upper[:] = (upper - vdot0[m.v_index]) * scale
        self.qp.update(self.H, self.f, self.lb, self.ub, self.limit_rows, self.limit_lower,
                       self.limit_upper)

    def _swing_acceleration(self, k: int, references) -> np.ndarray:
        m = self.model
        if references is None:
            ref = foot_reference(m.sole_positions[k], m.sole_quaternions[k])
        else:
            ref = references[k]
        kp, kd = self._gains_swing
        V = m.sole_velocities[k]
        linear = pd_acceleration(m.sole_positions[k], V[3:], ref[0:3], ref[7:10], ref[13:16],
                                 kp, kd)
        g = self._quat_swing
        angular = fast_orientation_acceleration(m.sole_quaternions[k], V[:3], ref[3:7],
                                                ref[10:13], ref[16:19], g.kp, g.kd, g.delta_sq)
        return np.concatenate((angular, linear))

    def _torso_acceleration(self, reference) -> np.ndarray:
        m = self.model
        if reference is None:
            reference = self.default_torso_reference()
        g = self._quat_torso
        return fast_orientation_acceleration(m.torso_quaternion, m.torso_angular_velocity,
                                             reference[:4], reference[4:7], _ZERO3, g.kp, g.kd,
                                             g.delta_sq)

    def default_torso_reference(self) -> np.ndarray:
        """Upright torso with the mean yaw of the two sole frames, at rest (7,)."""
        R = self.model.sole_rotations
        yaw = np.arctan2(R[:, 1, 0].sum(), R[:, 0, 0].sum())
        return np.array([np.cos(0.5 * yaw), 0.0, 0.0, np.sin(0.5 * yaw), 0.0, 0.0, 0.0])

    # ------------------------------------------------------------------ solve
    def compute(self, q, v, contact, com_force, foot_references=None, torso_reference=None,
                angular_momentum_reference=None) -> WbcSolution:
        """One controller tick; arguments as for :meth:`assemble`.  Never raises on a QP
        failure (returns the fallback torques with ``success=False``)."""
        start = time.perf_counter()
        self.assemble(q, v, contact, com_force, foot_references, torso_reference,
                      angular_momentum_reference)
        result = self.qp.solve()
        lay = self.layout
        self.solves += 1
        if result.success:
            u = result.x
            torques = np.clip(u[lay.torques], self.lb[:lay.num_torques],
                              self.ub[:lay.num_torques])
            forces = np.clip(u[lay.forces], 0.0, None)
            self._last_torques = torques
        else:
            self.failures += 1
            torques = self.fallback_torques()
            forces = np.zeros(lay.num_forces)
        wrenches = self.foot_wrenches(forces)
        tick = time.perf_counter() - start
        self.solve_times.append(result.solve_time_s)
        self.tick_times.append(tick)
        return WbcSolution(torques, forces, result.success, result.status, result.solve_time_s,
                           tick, wrenches)

    def fallback_torques(self) -> np.ndarray:
        """Torques used when the QP fails (see the module docstring)."""
        if self._last_torques is not None:
            return self._last_torques.copy()
        limits = self.model.torque_limits
        return np.clip(self.model.B.T @ self.model.bias, -limits, limits)

    def foot_wrenches(self, forces: np.ndarray) -> np.ndarray:
        """(2, 6) wrench ``[τ; F]`` of each foot about its sole origin (world) from ``p``."""
        m, lay = self.model, self.layout
        out = np.zeros((2, 6))
        for k in range(2):
            p = forces[k * lay.forces_per_foot:(k + 1) * lay.forces_per_foot]
            out[k] = contact_wrench(m.corner_positions[k], self.edges, m.sole_positions[k], p)
        return out

    def reset_statistics(self) -> None:
        """Clear the solve/failure counters and timing lists."""
        self.solves = self.failures = 0
        self.solve_times.clear()
        self.tick_times.clear()


def _check_references(com_force, foot_references, torso_reference, angular_momentum):
    com_force = as_finite_array("com_force_desired", com_force, (3,))
    if foot_references is not None:
        foot_references = as_finite_array("foot_references", foot_references,
                                          (2, FOOT_REFERENCE_SIZE))
    if torso_reference is not None:
        torso_reference = as_finite_array("torso_reference", torso_reference,
                                          (TORSO_REFERENCE_SIZE,))
        norm = np.linalg.norm(torso_reference[:4])
        if not norm > 1e-9:
            raise ConfigError(f"torso_reference quaternion={torso_reference[:4].tolist()!r} "
                              "has zero norm")
        torso_reference = torso_reference.copy()
        torso_reference[:4] /= norm
    if angular_momentum is None:
        angular_momentum = np.zeros(3)
    else:
        angular_momentum = as_finite_array("angular_momentum_reference", angular_momentum, (3,))
    return com_force, foot_references, torso_reference, angular_momentum
