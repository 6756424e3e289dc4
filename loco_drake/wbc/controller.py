"""Whole-body control kernel: model terms → task blocks → QP (4.31) → joint torques.

Each call of :meth:`WholeBodyControl.compute` on one tick's
:class:`~loco_drake.wbc.inputs.ControllerInputs`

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

import math
import time
from dataclasses import dataclass, field

import numpy as np

from loco_drake.robots.config import RobotConfig
from loco_drake.wbc.config import WbcConfig
from loco_drake.wbc.inputs import ControllerInputs
from loco_drake.wbc.kernels import (
    assemble_task_qp,
    foot_wrenches_from_forces,
    task_residual_norms,
)
from loco_drake.wbc.layout import DecisionLayout, foot_force_basis, pyramid_edges
from loco_drake.wbc.model import ControllerModel
from loco_drake.wbc.orientation import fast_orientation_acceleration
from loco_drake.wbc.qp import WholeBodyQp
from loco_drake.wbc.references import (  # noqa: F401 (re-exported)
    FOOT_REFERENCE_SIZE,
    TORSO_REFERENCE_SIZE,
    check_references,
    foot_reference,
)
from loco_drake.wbc.solvers import QpResult
from loco_drake.wbc.tasks import pd_acceleration

_ZERO3 = np.zeros(3)

#: Row slices of the stacked task matrix.
TASK_ROWS = {"com": slice(0, 6), "left_foot": slice(6, 12), "right_foot": slice(12, 18),
             "torso": slice(18, 21)}

#: What :attr:`WbcSolution.task_residuals` holds, in order: how far the solution misses
#: the CoM torque [N m] and force [N] the tasks ask for (4.11)-(4.13), each foot's linear
#: acceleration [m/s²] (4.21), the torso's angular acceleration [rad/s²] (4.24) (norms of
#: the unweighted task rows ``D u - d``), and the posture rows' root mean square [rad/s²]
#: (4.27).
TASK_RESIDUALS = ("com_torque_Nm", "com_force_N", "left_foot_mps2", "right_foot_mps2",
                  "torso_radps2", "posture_rms_radps2")
#: Every task residual of a failed tick (no solution to measure; residuals are norms ≥ 0, and
#: a finite marker keeps the controller's state finite).
NO_RESIDUAL = -1.0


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
        task_residuals: (6,) how far the solution misses each task, :data:`TASK_RESIDUALS`
            (:data:`NO_RESIDUAL` when the QP failed).
    """

    torques: np.ndarray
    forces: np.ndarray
    success: bool
    status: object
    solve_time_s: float
    tick_time_s: float
    foot_wrenches: np.ndarray = field(default_factory=lambda: np.zeros((2, 6)))
    task_residuals: np.ndarray = field(
        default_factory=lambda: np.full(len(TASK_RESIDUALS), NO_RESIDUAL))


class WholeBodyControl:
    """The whole-body QP controller of chapter 4 for one robot.

    Args:
        robot: Robot description.
        config: QP weights, gains and solver, stated for the bundled humanoid; ``config``
            (the attribute) holds them as applied, rescaled to ``robot``
            (:meth:`WbcConfig.scaled_to_robot`).

    Raises:
        ConfigError: invalid robot names/limits/friction or config values.

    Holds one model Context and the QP: one caller at a time.  Statistics ``solves``,
    ``failures`` and the per-tick ``solve_times``/``tick_times`` [s] accumulate over calls.
    """

    def __init__(self, robot: RobotConfig, config: WbcConfig | None = None) -> None:
        cfg = config if config is not None else WbcConfig()
        cfg.validate()
        robot.validate()
        self.robot = robot
        self.model = m = ControllerModel(robot)
        self.config = cfg = cfg.scaled_to_robot(m.mass, robot.length_scale)
        self.layout = lay = DecisionLayout(m.num_actuators,
                                            corners_per_foot=len(robot.sole_corners))
        self.edges = pyramid_edges(robot.friction * cfg.friction_margin)
        self.E = foot_force_basis(self.edges, lay.corners_per_foot)
        nv, nu, na = m.num_velocities, lay.size, m.num_actuators
        self.num_rows = 21 + na
        self.qp = WholeBodyQp(lay, na if cfg.joint_limits else 0, cfg.solver)
        self.posture_reference = m.q_nominal[m.q_index].copy()
        self._q_act = _as_slice(m.q_index)
        self._v_act = _as_slice(m.v_index)
        self._rhs = np.zeros((nv, nu + 1))
        self._rhs[:, :na] = m.B
        self._a15 = np.zeros(15)
        self.D = np.zeros((self.num_rows, nu))
        self.D[3:6, na:] = np.tile(self.edges, (1, 2 * lay.corners_per_foot))  # ΣF rows
        self.d = np.zeros(self.num_rows)
        self.damping = np.concatenate((np.full(na, cfg.torque_damping_weight),
                                       np.full(lay.num_forces, cfg.force_damping_weight)))
        self.H = np.zeros((nu, nu))
        self.f = np.zeros(nu)
        self.lb = np.concatenate((-m.torque_limits, np.zeros(lay.num_forces)))
        self._weights = {}
        self._upper = {}
        for contact in ((False, False), (True, False), (False, True), (True, True)):
            self._weights[contact], self._upper[contact] = self._contact_constants(contact)
        self.w = self._weights[(True, True)]
        self.ub = self._upper[(True, True)]
        self.limit_rows = np.zeros((na, nu))
        self.limit_lower = np.zeros(na)
        self.limit_upper = np.zeros(na)
        self._gains_swing = cfg.pd_gains(cfg.swing_eigenvalue)
        self._gains_posture = cfg.pd_gains(cfg.posture_eigenvalue)
        self._quat_swing = cfg.quaternion_gains(cfg.swing_eigenvalue)
        self._quat_torso = cfg.quaternion_gains(cfg.torso_eigenvalue)
        aca = cfg.aca
        self._v_index = np.ascontiguousarray(m.v_index, dtype=np.int64)
        self._edges_T = np.ascontiguousarray(self.edges)
        self._aca_limits = np.vstack((m.q_lower, m.q_upper, m.v_max,
                                      np.full(na, 1.0 if cfg.joint_limits else 0.0)))
        self._aca_gains = np.array((aca.stiffness, aca.damping, aca.velocity_eigenvalue))
        self._chol = np.zeros((nv, nv))
        self._X = np.zeros((nv, nu + 1))
        self._DT = np.zeros((nu, self.num_rows))
        self._WDT = np.zeros((nu, self.num_rows))
        self.Q, self.vdot0 = self._X[:, :nu], self._X[:, nu]
        self._last_torques = None
        self._u = np.zeros(nu)
        self._residual_rows = np.zeros(self.num_rows)
        self.solves = 0
        self.failures = 0
        self.solve_times: list[float] = []
        self.tick_times: list[float] = []

    def _contact_constants(self, contact) -> tuple[np.ndarray, np.ndarray]:
        """Row weights ``w`` and the upper box ``ub`` for a contact combination."""
        cfg, lay = self.config, self.layout
        w = np.empty(self.num_rows)
        w[0:3] = cfg.com_torque_weight
        w[3:6] = cfg.com_force_weight
        for k in range(2):
            weight = cfg.stance_foot_weight if contact[k] else cfg.swing_foot_weight
            w[6 + 6 * k:9 + 6 * k] = weight * cfg.foot_angular_scale
            w[9 + 6 * k:12 + 6 * k] = weight
        w[18:21] = cfg.torso_weight
        w[21:] = cfg.posture_weight
        for k in range(2):
            if not contact[k]:  # the posture rows of a swinging leg
                w[21 + self.model.leg_actuators[k]] *= cfg.swing_leg_posture_scale
        ub = np.concatenate((self.model.torque_limits, np.zeros(lay.num_forces)))
        for k in range(2):
            ub[lay.foot_forces(k)] = cfg.max_force if contact[k] else 0.0
        return w, ub

    # ------------------------------------------------------------------ assembly
    def assemble(self, inputs: ControllerInputs) -> bool:
        """Evaluate the model and fill ``D, d, w, H, f``, the box and the ACA rows.

        Returns False (and leaves the QP unchanged) if ``q, v`` are not finite or the
        model's mass matrix is not positive definite at ``q``.

        Args:
            inputs: The tick's state, contact flags, desired CoM force and references.
        """
        cfg, m = self.config, self.model
        q, v, contact = inputs.q, inputs.v, inputs.contact
        com_force, foot_references, torso_reference, L_ref = check_references(
            inputs.com_force, inputs.foot_references, inputs.torso_reference,
            inputs.angular_momentum_reference)
        if not (np.isfinite(q).all() and np.isfinite(v).all()):
            return False  # a diverged state: the tick fails (Drake rejects it)
        m.update(q, v)
        contact = (bool(contact[0]), bool(contact[1]))
        # Feet (4.21) and torso (4.24) desired accelerations.
        a15 = self._a15
        for k in range(2):
            if contact[k]:
                if cfg.stance_damping:
                    a15[6 * k:6 * k + 6] = -cfg.stance_damping * m.task_velocity[6 * k:6 * k + 6]
                else:
                    a15[6 * k:6 * k + 6] = 0.0
            else:
                a15[6 * k:6 * k + 6] = self._swing_acceleration(k, foot_references)
        a15[12:15] = self._torso_acceleration(torso_reference)
        # CoM wrench (4.11)-(4.13) with angular momentum regulation (4.10): the force rows
        # of D are constant, the torque rows are filled by the kernel.
        D, d = self.D, self.d
        L = m.angular_momentum
        gain = cfg.angular_momentum_gain
        d[0] = -gain * (L[0] - L_ref[0])  # (4.10)
        d[1] = -gain * (L[1] - L_ref[1])
        d[2] = -gain * (L[2] - L_ref[2])
        d[3:6] = com_force
        self.w = w = self._weights[contact]
        self.ub = self._upper[contact]
        # (4.7) v̇ = Q u + v̇_0, task, posture and ACA rows, cost (4.30): one compiled call.
        ok = assemble_task_qp(
            m.M, self._rhs, m.corner_jacobians, self._edges_T, m.bias, m.task_jacobian,
            m.task_bias, a15, m.corner_positions.reshape(-1, 3), m.com, m.q[self._q_act],
            m.v[self._v_act], self._v_index, self.posture_reference, self._gains_posture[0],
            self._gains_posture[1], w, self.damping, self._aca_limits, self._aca_gains,
            self._chol, self._X, self._DT, self._WDT, D, d, self.H, self.f, self.limit_rows,
            self.limit_lower, self.limit_upper)  # Q, v̇_0 are views of _X
        if not ok:  # the mass matrix is not positive definite: the tick fails
            return False
        self.qp.update(self.H, self.f, self.lb, self.ub, self.limit_rows, self.limit_lower,
                       self.limit_upper)
        return True

    def _swing_acceleration(self, k: int, references) -> np.ndarray:
        m = self.model
        if references is None:
            ref = foot_reference(m.sole_positions[k], m.sole_quaternions[k])
        else:
            ref = references[k]
        kp, kd = self._gains_swing
        V = m.task_velocity[6 * k:6 * k + 6]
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
        s = c = 0.0
        for w, x, y, z in self.model.sole_quaternions.tolist():
            s += 2.0 * (w * z + x * y)
            c += 1.0 - 2.0 * (y * y + z * z)
        half = 0.5 * math.atan2(s, c)
        return np.array([math.cos(half), 0.0, 0.0, math.sin(half), 0.0, 0.0, 0.0])

    # ------------------------------------------------------------------ solve
    def compute(self, inputs: ControllerInputs) -> WbcSolution:
        """One controller tick on ``inputs`` (as for :meth:`assemble`).  Never raises on a QP
        failure (returns the fallback torques with ``success=False``)."""
        start = time.perf_counter()
        if self.assemble(inputs):
            result = self.qp.solve()
        else:
            result = QpResult(np.zeros(self.layout.size), False, "model", 0.0)
        lay = self.layout
        self.solves += 1
        if result.success:
            u = result.x
            # Remove solver round-off outside the box (np.clip is slower for small arrays).
            torques = np.minimum(np.maximum(u[lay.torques], self.lb[:lay.num_torques]),
                                 self.ub[:lay.num_torques])
            forces = np.maximum(u[lay.forces], 0.0)
            self._last_torques = torques
            residuals = self.task_residuals(torques, forces)
        else:
            self.failures += 1
            torques = self.fallback_torques()
            forces = np.zeros(lay.num_forces)
            residuals = np.full(len(TASK_RESIDUALS), NO_RESIDUAL)
        wrenches = self.foot_wrenches(forces)
        tick = time.perf_counter() - start
        self.solve_times.append(result.solve_time_s)
        self.tick_times.append(tick)
        return WbcSolution(torques, forces, result.success, result.status, result.solve_time_s,
                           tick, wrenches, residuals)

    def task_residuals(self, torques: np.ndarray, forces: np.ndarray) -> np.ndarray:
        """:data:`TASK_RESIDUALS` (6,) of the decision ``u = [τ; p]`` on the task rows of the
        last :meth:`assemble`: which tasks the weighted QP gave up, and by how much."""
        u = self._u
        na = self.layout.num_torques
        u[:na] = torques
        u[na:] = forces
        out = np.empty(len(TASK_RESIDUALS))
        task_residual_norms(self.D, self.d, u, self._residual_rows, out)
        return out

    def fallback_torques(self) -> np.ndarray:
        """Torques used when the QP fails (see the module docstring)."""
        if self._last_torques is not None:
            return self._last_torques.copy()
        limits = self.model.torque_limits
        return np.clip(self.model.B.T @ self.model.bias, -limits, limits)

    def foot_wrenches(self, forces: np.ndarray) -> np.ndarray:
        """(2, 6) wrench ``[τ; F]`` of each foot about its sole origin (world) from ``p``.

        Uses the CoM rows of ``D`` (the wrench map about the CoM) and shifts the torque to
        each sole origin: ``τ_S = τ_com + (x_com - p_S) × F``.
        """
        m = self.model
        out = np.empty((2, 6))
        foot_wrenches_from_forces(self.D, np.ascontiguousarray(forces, dtype=float), m.com,
                                  m.sole_positions, self.layout.num_torques, out)
        return out

    def reset_statistics(self) -> None:
        """Clear the solve/failure counters and timing lists."""
        self.solves = self.failures = 0
        self.solve_times.clear()
        self.tick_times.clear()


def _as_slice(index: np.ndarray):
    """A slice equal to a contiguous index array (views instead of copies), else the array."""
    if index.size and np.array_equal(index, np.arange(index[0], index[0] + index.size)):
        return slice(int(index[0]), int(index[0]) + index.size)
    return index
