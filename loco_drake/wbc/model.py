"""Controller-side robot model: the dynamics and kinematics terms the QP needs each tick.

A continuous-time ``MultibodyPlant`` of the robot alone (no ground, no SceneGraph) with its
own Context evaluates, in Drake's convention ``M v̇ + C v = τ_g + B τ + Σ Jᵀ F``:

* ``M`` and the bias ``n = C v - τ_g`` (so ``v̇ = M⁻¹(B τ + Σ Jᵀ F - n)``, (4.5)-(4.7));
* per foot the translational Jacobian of its 4 sole corners (one batched call), the
  spatial Jacobian ``J = [J_ω; J_v]`` of its sole frame and its bias acceleration ``J̇ v``
  (the hybrid velocity of (4.18)-(4.19): angular and translational, both in world);
* the torso's angular Jacobian and bias (4.22)-(4.23);
* the CoM and the angular momentum about it (4.9).

The terms come from two compiled calls (:class:`~loco_drake.tools.rigid_body_dynamics.
TreeDynamics`, the same numbers as Drake's to rounding) where the robot's joints allow it,
and otherwise from Drake's calls on the plant's Context; ``uses_compiled_dynamics`` says
which, and ``compiled=False`` asks for Drake's.

All work is in generalized velocities ``v`` (Drake's floating base has ``v = [ω_W; v_W]``
and ``q̇ ≠ v`` for its quaternion), so every acceleration is ``v̇``.

The object keeps one scratch Context: it is not thread-safe and serves one caller.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, MultibodyForces

from loco_drake.errors import ConfigError
from loco_drake.robots.config import RobotConfig
from loco_drake.robots.model import (
    AddHumanoid,
    actuated_joint_names,
    nominal_positions,
    torque_limits,
    validate_against_plant,
)


class ControllerModel:
    """Dynamics/kinematics evaluator of one robot for the whole-body QP.

    Args:
        config: Robot description (names of feet, soles, torso, limits).
        compiled: evaluate with the compiled tree dynamics where the joints allow it
            (False: always Drake's calls).

    Raises:
        ConfigError: an unknown body/frame/joint in ``config`` or a non-positive limit.

    After :meth:`update` the attributes below hold the terms at ``(q, v)``; the arrays
    ``q, v``, the Jacobians, biases, corner and sole poses are overwritten in place by the
    next call (copy what must outlive a tick).
    """

    def __init__(self, config: RobotConfig, compiled: bool = True) -> None:
        config.validate()
        plant = MultibodyPlant(0.0)
        instance = AddHumanoid(plant, config)
        validate_against_plant(config, plant, instance)
        plant.Finalize()
        validate_against_plant(config, plant, instance)
        self.config = config
        self.plant = plant
        self.instance = instance
        self.context = plant.CreateDefaultContext()
        self.num_positions = plant.num_positions()
        self.num_velocities = plant.num_velocities()
        self.joint_names = actuated_joint_names(plant, instance)
        self.num_actuators = len(self.joint_names)
        self.B = plant.MakeActuationMatrix()
        self.torque_limits = torque_limits(plant, config, instance)
        if np.any(~(self.torque_limits > 0.0)):
            bad = {n: t for n, t in zip(self.joint_names, self.torque_limits) if not t > 0}
            raise ConfigError(f"torque_limits={bad!r} must be > 0")
        joints = [plant.GetJointByName(n, instance) for n in self.joint_names]
        self.q_index = np.array([j.position_start() for j in joints])
        self.v_index = np.array([j.velocity_start() for j in joints])
        self.q_lower = np.array([j.position_lower_limits()[0] for j in joints])
        self.q_upper = np.array([j.position_upper_limits()[0] for j in joints])
        self.v_max = np.minimum(
            np.array([-j.velocity_lower_limits()[0] for j in joints]),
            np.array([j.velocity_upper_limits()[0] for j in joints]),
        )
        self.q_nominal = nominal_positions(plant, config, instance)
        #: Actuator indices of the joints between the pelvis and each foot (left, right).
        self.leg_actuators = tuple(
            _actuators_on_path(plant, instance, config.pelvis_body, name, self.joint_names)
            for name in config.foot_bodies)
        self.mass = plant.CalcTotalMass(self.context)
        self.gravity = float(-plant.gravity_field().gravity_vector()[2])
        self._world = plant.world_frame()
        self._feet = [plant.GetBodyByName(n, instance).body_frame() for n in config.foot_bodies]
        self._soles = [plant.GetFrameByName(n, instance) for n in config.sole_frames]
        self._torso = plant.GetBodyByName(config.torso_body, instance)
        self._torso_frame = self._torso.body_frame()
        self._zero3 = np.zeros(3)
        self._corners_F = config.sole_corners_array.T.copy()  # (3, 4) in the foot frame
        n = self.num_velocities
        #: Stacked task rows: left sole [ω; v] (6), right sole (6), torso ω (3).
        self.task_jacobian = np.zeros((15, n))
        self.task_bias = np.zeros(15)
        #: (2, 3 n_c, n_v) translational Jacobians of each foot's sole corners (world).
        self.corner_jacobians = np.zeros((2, 3 * self._corners_F.shape[1], n))
        self._x = np.zeros(self.num_positions + n)
        self.q, self.v = self._x[:self.num_positions], self._x[self.num_positions:]
        self._forces = MultibodyForces(plant)
        self._zero_v = np.zeros(n)
        self.task_velocity = np.zeros(15)
        self.corner_positions = np.zeros((2, self._corners_F.shape[1], 3))
        self.sole_positions = np.zeros((2, 3))
        self.sole_quaternions = np.zeros((2, 4))
        self._dynamics = self._compiled_dynamics() if compiled else None

    def _compiled_dynamics(self):
        """The :class:`TreeDynamics` of the soles, torso and corners, or None where it does
        not cover the robot.  Its frame rows are ordered so that the task rows, corner and
        sole positions and quaternions are views of its arrays."""
        from loco_drake.tools.rigid_body_dynamics import TreeDynamics

        frames, orientations = [], []
        for sole in self._soles:
            X_BS = sole.GetFixedPoseInBodyFrame()
            frames.append((sole.body().name(), X_BS.translation()))
            orientations.append((sole.body().name(), X_BS.rotation().matrix()))
        frames.append((self._torso.name(), np.zeros(3)))
        orientations.append((self._torso.name(), np.eye(3)))
        for foot in self._feet:
            frames.append((foot.body().name(), self._corners_F.T))
        try:
            dynamics = TreeDynamics(self.plant, self.instance, frames, orientations)
        except ConfigError:
            return None
        n, nc = self.num_velocities, self._corners_F.shape[1]
        # rows: left sole [ω; v], right sole [ω; v], torso [ω; (v)], then the corners
        self.task_jacobian = dynamics.frame_jacobians[:3].reshape(18, n)[:15]
        self.task_bias = dynamics.frame_bias[:3].reshape(18)[:15]
        self.sole_positions = dynamics.frame_positions[:2]
        self.corner_positions = dynamics.frame_positions[3:].reshape(2, nc, 3)
        self.sole_quaternions = dynamics.frame_quaternions[:2]
        self._corner_rows = self.corner_jacobians.reshape(2 * nc, 3, n)  # a view
        return dynamics

    @property
    def uses_compiled_dynamics(self) -> bool:
        """True if :meth:`update` evaluates with the compiled tree dynamics."""
        return self._dynamics is not None

    def update(self, q: np.ndarray, v: np.ndarray) -> None:
        """Evaluate every term at positions ``q`` [rad, m] and velocities ``v`` [rad/s, m/s]."""
        if self._dynamics is not None:
            self._update_compiled(q, v)
            return
        plant, ctx, world, kv = self.plant, self.context, self._world, JacobianWrtVariable.kV
        zero, corners = self._zero3, self._corners_F
        x = self._x
        nq = self.num_positions
        x[:nq] = q
        x[nq:] = v
        self.q, self.v = x[:nq], x[nq:]
        plant.SetPositionsAndVelocities(ctx, x)
        self.M = plant.CalcMassMatrix(ctx)
        # n = C v - τ_g: inverse dynamics at v̇ = 0 with the force elements (gravity).
        plant.CalcForceElementsContribution(ctx, self._forces)
        self.bias = plant.CalcInverseDynamics(ctx, self._zero_v, self._forces)
        feet, soles = self._feet, self._soles
        Jc = self.corner_jacobians
        Jc[0] = plant.CalcJacobianTranslationalVelocity(ctx, kv, feet[0], corners, world, world)
        Jc[1] = plant.CalcJacobianTranslationalVelocity(ctx, kv, feet[1], corners, world, world)
        P = self.corner_positions
        P[0] = plant.CalcPointsPositions(ctx, feet[0], corners, world).T
        P[1] = plant.CalcPointsPositions(ctx, feet[1], corners, world).T
        torso = self._torso_frame
        J = self.task_jacobian
        J[0:6] = plant.CalcJacobianSpatialVelocity(ctx, kv, soles[0], zero, world, world)
        J[6:12] = plant.CalcJacobianSpatialVelocity(ctx, kv, soles[1], zero, world, world)
        J[12:15] = plant.CalcJacobianSpatialVelocity(ctx, kv, torso, zero, world, world)[:3]
        b = self.task_bias
        b[0:6] = plant.CalcBiasSpatialAcceleration(ctx, kv, soles[0], zero, world,
                                                   world).get_coeffs()
        b[6:12] = plant.CalcBiasSpatialAcceleration(ctx, kv, soles[1], zero, world,
                                                    world).get_coeffs()
        b[12:15] = plant.CalcBiasSpatialAcceleration(ctx, kv, torso, zero, world,
                                                     world).rotational()
        np.matmul(J, self.v, out=self.task_velocity)
        X0, X1 = soles[0].CalcPoseInWorld(ctx), soles[1].CalcPoseInWorld(ctx)
        self.sole_positions[0] = X0.translation()
        self.sole_positions[1] = X1.translation()
        self.sole_quaternions[0] = X0.rotation().ToQuaternion().wxyz()
        self.sole_quaternions[1] = X1.rotation().ToQuaternion().wxyz()
        self.torso_quaternion = torso.CalcPoseInWorld(ctx).rotation().ToQuaternion().wxyz()
        self.com = plant.CalcCenterOfMassPositionInWorld(ctx)
        self.angular_momentum = plant.CalcSpatialMomentumInWorldAboutPoint(
            ctx, self.com).rotational()

    def _update_compiled(self, q: np.ndarray, v: np.ndarray) -> None:
        d = self._dynamics
        d.update(q, v)  # fills the task rows, sole and corner views
        self.q, self.v = d.q, d.v
        self.M, self.bias = d.M, d.bias
        self._corner_rows[:] = d.frame_jacobians[3:, 3:]
        np.matmul(self.task_jacobian, self.v, out=self.task_velocity)
        self.torso_quaternion = d.frame_quaternions[2].copy()
        self.com = d.com.copy()
        self.angular_momentum = d.angular_momentum_about_com()

    @property
    def sole_jacobians(self) -> np.ndarray:
        """(2, 6, n_v) spatial Jacobians ``[J_ω; J_v]`` of the sole frames (world)."""
        return self.task_jacobian[:12].reshape(2, 6, -1)

    @property
    def sole_bias(self) -> np.ndarray:
        """(2, 6) bias accelerations ``J̇ v`` of the sole frames."""
        return self.task_bias[:12].reshape(2, 6)

    @property
    def sole_velocities(self) -> np.ndarray:
        """(2, 6) spatial velocities ``[ω; v]`` of the sole frames."""
        return self.task_velocity[:12].reshape(2, 6)

    @property
    def sole_rotations(self) -> np.ndarray:
        """(2, 3, 3) rotation matrices ``R_WS`` of the sole frames."""
        return np.array([RotationMatrix(Quaternion(q)).matrix() for q in self.sole_quaternions])

    @property
    def torso_jacobian(self) -> np.ndarray:
        """(3, n_v) angular Jacobian of the torso (world)."""
        return self.task_jacobian[12:15]

    @property
    def torso_bias(self) -> np.ndarray:
        """(3,) angular bias acceleration of the torso."""
        return self.task_bias[12:15]

    @property
    def torso_angular_velocity(self) -> np.ndarray:
        """(3,) ``ω_W`` of the torso [rad/s]."""
        return self.task_velocity[12:15]

    @property
    def joint_positions(self) -> np.ndarray:
        """[rad] actuated joint angles at the last :meth:`update` (actuator order)."""
        return self.q[self.q_index]

    @property
    def joint_velocities(self) -> np.ndarray:
        """[rad/s] actuated joint rates at the last :meth:`update` (actuator order)."""
        return self.v[self.v_index]


def _actuators_on_path(plant: MultibodyPlant, instance, root_body: str, body: str,
                       joint_names) -> np.ndarray:
    """Indices into ``joint_names`` (the actuated joints) of the joints on the kinematic
    path from ``root_body`` down to ``body`` (e.g. a leg: pelvis to foot), in path order
    from the root."""
    from loco_drake.tools.com_kinematics import inboard_joints

    inboard = inboard_joints(plant, instance)
    root = plant.GetBodyByName(root_body, instance).index()
    column = {name: i for i, name in enumerate(joint_names)}
    path = []
    current = plant.GetBodyByName(body, instance).index()
    while current != root and current in inboard:
        joint = inboard[current]
        if joint.name() in column:
            path.append(column[joint.name()])
        current = joint.parent_body().index()
    return np.array(path[::-1], dtype=np.int64)
