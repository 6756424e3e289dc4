"""Controller-side robot model: the dynamics and kinematics terms the QP needs each tick.

A continuous-time ``MultibodyPlant`` of the robot alone (no ground, no SceneGraph) with its
own Context evaluates, in Drake's convention ``M v̇ + C v = τ_g + B τ + Σ Jᵀ F``:

* ``M`` and the bias ``n = C v - τ_g`` (so ``v̇ = M⁻¹(B τ + Σ Jᵀ F - n)``, (4.5)-(4.7));
* per foot the translational Jacobian of its 4 sole corners (one batched call), the
  spatial Jacobian ``J = [J_ω; J_v]`` of its sole frame and its bias acceleration ``J̇ v``
  (the hybrid velocity of (4.18)-(4.19): angular and translational, both in world);
* the torso's angular Jacobian and bias (4.22)-(4.23);
* the CoM, its velocity and the angular momentum about it (4.9).

All work is in generalized velocities ``v`` (Drake's floating base has ``v = [ω_W; v_W]``
and ``q̇ ≠ v`` for its quaternion), so every acceleration is ``v̇``.

The object keeps one scratch Context: it is not thread-safe and serves one caller.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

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

    Raises:
        ConfigError: an unknown body/frame/joint in ``config`` or a non-positive limit.

    After :meth:`update` the attributes below hold the terms at ``(q, v)`` (each call binds
    new arrays).
    """

    def __init__(self, config: RobotConfig) -> None:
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
        nc = self._corners_F.shape[1]
        self.corner_jacobians = np.zeros((2, 3 * nc, n))
        self.corner_positions = np.zeros((2, nc, 3))
        self.sole_jacobians = np.zeros((2, 6, n))
        self.sole_bias = np.zeros((2, 6))
        self.sole_positions = np.zeros((2, 3))
        self.sole_rotations = np.zeros((2, 3, 3))
        self.sole_quaternions = np.zeros((2, 4))
        self.sole_velocities = np.zeros((2, 6))
        self.torso_jacobian = np.zeros((3, n))
        self.torso_bias = np.zeros(3)
        self.torso_rotation = np.eye(3)
        self.torso_quaternion = np.array([1.0, 0.0, 0.0, 0.0])
        self.torso_angular_velocity = np.zeros(3)
        self.M = np.zeros((n, n))
        self.bias = np.zeros(n)
        self.com = np.zeros(3)
        self.com_velocity = np.zeros(3)
        self.angular_momentum = np.zeros(3)
        self.q = np.zeros(self.num_positions)
        self.v = np.zeros(n)

    def update(self, q: np.ndarray, v: np.ndarray) -> None:
        """Evaluate every term at positions ``q`` [rad, m] and velocities ``v`` [rad/s, m/s]."""
        plant, ctx, world, kv = self.plant, self.context, self._world, JacobianWrtVariable.kV
        zero, corners = self._zero3, self._corners_F
        self.q = q = np.array(q, dtype=float)
        self.v = v = np.array(v, dtype=float)
        plant.SetPositionsAndVelocities(ctx, np.concatenate((q, v)))
        self.M = plant.CalcMassMatrix(ctx)
        self.bias = plant.CalcBiasTerm(ctx) - plant.CalcGravityGeneralizedForces(ctx)
        cj, cp, sj, sb, sp, sr, sq = [], [], [], [], [], [], []
        for foot, sole in zip(self._feet, self._soles):
            cj.append(plant.CalcJacobianTranslationalVelocity(ctx, kv, foot, corners, world,
                                                              world))
            cp.append(plant.CalcPointsPositions(ctx, foot, corners, world).T)
            sj.append(plant.CalcJacobianSpatialVelocity(ctx, kv, sole, zero, world, world))
            sb.append(plant.CalcBiasSpatialAcceleration(ctx, kv, sole, zero, world,
                                                        world).get_coeffs())
            X_WS = sole.CalcPoseInWorld(ctx)
            sp.append(X_WS.translation())
            R_WS = X_WS.rotation()
            sr.append(R_WS.matrix())
            sq.append(R_WS.ToQuaternion().wxyz())
        self.corner_jacobians = np.array(cj)
        self.corner_positions = np.array(cp)
        self.sole_jacobians = np.array(sj)
        self.sole_bias = np.array(sb)
        self.sole_positions = np.array(sp)
        self.sole_rotations = np.array(sr)
        self.sole_quaternions = np.array(sq)
        self.sole_velocities = self.sole_jacobians @ v
        torso = self._torso_frame
        self.torso_jacobian = plant.CalcJacobianSpatialVelocity(
            ctx, kv, torso, zero, world, world)[:3]
        self.torso_bias = plant.CalcBiasSpatialAcceleration(
            ctx, kv, torso, zero, world, world).rotational()
        R_WT = torso.CalcPoseInWorld(ctx).rotation()
        self.torso_rotation = R_WT.matrix()
        self.torso_quaternion = R_WT.ToQuaternion().wxyz()
        self.torso_angular_velocity = self.torso_jacobian @ v
        self.com = plant.CalcCenterOfMassPositionInWorld(ctx)
        self.com_velocity = plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx)
        self.angular_momentum = plant.CalcSpatialMomentumInWorldAboutPoint(
            ctx, self.com).rotational()

    @property
    def joint_positions(self) -> np.ndarray:
        """[rad] actuated joint angles at the last :meth:`update` (actuator order)."""
        return self.q[self.q_index]

    @property
    def joint_velocities(self) -> np.ndarray:
        """[rad/s] actuated joint rates at the last :meth:`update` (actuator order)."""
        return self.v[self.v_index]
