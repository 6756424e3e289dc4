"""Humanoid model in a ``MultibodyPlant``: loading, validation, nominal state, limits, ground.

Typical use::

    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3), builder)
    robot = AddHumanoid(plant, config)
    AddGround(plant, config)
    plant.Finalize()
    validate_against_plant(config, plant, robot)
    q0 = nominal_positions(plant, config, robot)
"""

from __future__ import annotations

import difflib

import numpy as np
from pydrake.geometry import Box
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

from loco_drake.errors import ConfigError
from loco_drake.robots.config import RobotConfig
from loco_drake.robots.humanoid_urdf import ROBOT_FRICTION
from loco_drake.tools.validation import check_positive

#: Tolerance [m] on the sole frame origin versus the mean of the configured sole corners.
SOLE_FRAME_TOLERANCE = 1e-6


def AddHumanoid(
    plant: MultibodyPlant, config: RobotConfig, model_name: str | None = None
) -> ModelInstanceIndex:
    """Parse ``config.model_path`` into ``plant`` (before ``Finalize``) and return its instance.

    The root link (``config.pelvis_body``) gets Drake's automatic floating joint at
    ``Finalize``.  The effort limits of the actuators are set to ``config.torque_limits``
    where given (the model's own efforts are kept for the other joints).

    Args:
        plant: An unfinalized plant, registered with a SceneGraph for contact.
        config: Robot config naming the model file.
        model_name: Optional model-instance name (default: the robot name in the file);
            needed to add a second copy of the same robot.
    """
    path = config.model_path
    if not path.is_file():
        raise ConfigError(f"model_file={str(path)!r} does not exist")
    parser = Parser(plant, model_name) if model_name else Parser(plant)
    (instance,) = parser.AddModels(str(path))
    names = _actuated_joint_map(plant, instance)
    for joint_name, limit in config.torque_limits.items():
        if joint_name in names:
            names[joint_name].set_effort_limit(float(limit))
    return instance


def validate_against_plant(
    config: RobotConfig, plant: MultibodyPlant, model_instance: ModelInstanceIndex | None = None
) -> None:
    """Check that every name in ``config`` exists in ``plant`` (instance ``model_instance``).

    Checks bodies (pelvis, torso, feet), frames (soles), and the joints of
    ``nominal_posture`` and ``torque_limits`` (the latter must be actuated).  For a
    finalized plant it also checks that each sole frame is fixed to its foot at the mean of
    ``sole_corners`` and that the pelvis is a floating base.

    Raises:
        ConfigError: naming the field, the bad name and close candidates.
    """
    instance = _instance(plant, model_instance)
    bodies = _names(plant.GetBodyIndices(instance), plant.get_body)
    frames = _names(plant.GetFrameIndices(instance), plant.get_frame)
    joints = _names(plant.GetJointIndices(instance), plant.get_joint)
    actuated = list(_actuated_joint_map(plant, instance))
    for field in ("pelvis_body", "torso_body", "left_foot_body", "right_foot_body"):
        _require(field, getattr(config, field), bodies, "body")
    for field in ("left_sole_frame", "right_sole_frame"):
        _require(field, getattr(config, field), frames, "frame")
    for joint in config.nominal_posture:
        _require("nominal_posture", joint, joints, "joint")
    for joint in config.torque_limits:
        _require("torque_limits", joint, actuated, "actuated joint")
    if plant.is_finalized():
        _check_sole_frames(config, plant, instance)
        pelvis = plant.GetBodyByName(config.pelvis_body, instance)
        if not pelvis.is_floating_base_body():
            raise ConfigError(f"pelvis_body={config.pelvis_body!r} is not a floating base")


def nominal_positions(
    plant: MultibodyPlant, config: RobotConfig, model_instance: ModelInstanceIndex | None = None
) -> np.ndarray:
    """Generalized positions q0 [rad, m] of the whole plant in the nominal posture.

    Joint angles come from ``config.nominal_posture`` (others 0).  The floating base is
    upright and placed by forward kinematics so that the lowest sole corner is at z = 0 and
    the midpoint of the two sole centres is at x = y = 0.  Other model instances keep
    their default positions.  Requires a finalized plant.
    """
    instance = _instance(plant, model_instance)
    context = plant.CreateDefaultContext()
    for joint_name, angle in config.nominal_posture.items():
        plant.GetJointByName(joint_name, instance).set_angle(context, float(angle))
    pelvis = plant.GetBodyByName(config.pelvis_body, instance)
    plant.SetFreeBodyPose(context, pelvis, RigidTransform())
    corners = config.sole_corners_array
    p_WC = [
        plant.GetBodyByName(foot, instance).EvalPoseInWorld(context).multiply(corners.T).T
        for foot in config.foot_bodies
    ]
    centres = [
        plant.GetBodyByName(foot, instance).EvalPoseInWorld(context).multiply(config.sole_center)
        for foot in config.foot_bodies
    ]
    mid = 0.5 * (centres[0] + centres[1])
    offset = np.array([-mid[0], -mid[1], -np.vstack(p_WC)[:, 2].min()])
    plant.SetFreeBodyPose(context, pelvis, RigidTransform(offset))
    return plant.GetPositions(context)


def actuated_joint_names(
    plant: MultibodyPlant, model_instance: ModelInstanceIndex | None = None
) -> list[str]:
    """Names of the actuated joints in actuator (JointActuatorIndex) order."""
    return list(_actuated_joint_map(plant, _instance(plant, model_instance)))


def torque_limits(
    plant: MultibodyPlant,
    config: RobotConfig,
    model_instance: ModelInstanceIndex | None = None,
) -> np.ndarray:
    """[N m] torque limit of each actuator in actuator order.

    ``config.torque_limits`` where given, the model's effort limit otherwise.
    """
    joint_map = _actuated_joint_map(plant, _instance(plant, model_instance))
    return np.array(
        [
            float(config.torque_limits.get(name, actuator.effort_limit()))
            for name, actuator in joint_map.items()
        ]
    )


def ground_friction_for(friction: float, robot_friction: float = ROBOT_FRICTION) -> float:
    """Ground friction coefficient giving the combined coefficient ``friction`` [-].

    Drake combines two coefficients as mu = 2 mu_a mu_b / (mu_a + mu_b); solving for the
    ground's coefficient mu_g given the robot's mu_r yields mu_g = mu mu_r / (2 mu_r - mu),
    which exists for mu < 2 mu_r.
    """
    if not 0.0 < friction < 2.0 * robot_friction:
        raise ConfigError(
            f"friction={friction!r} must be in (0, {2.0 * robot_friction:g}) for robot "
            f"geometries with friction {robot_friction:g}"
        )
    return friction * robot_friction / (2.0 * robot_friction - friction)


def AddGround(
    plant: MultibodyPlant,
    config: RobotConfig,
    robot_friction: float = ROBOT_FRICTION,
    name: str = "ground",
    size: float = 200.0,
):
    """Register a flat ground on the world body of ``plant``: a ``size`` x ``size`` x 1 m
    box [m] centred at the origin with its top face at z = 0.

    (A box rather than a ``HalfSpace``, which makes SceneGraph warn about deformable
    contact.)

    Its friction is chosen with :func:`ground_friction_for` so that the robot-ground
    contact has exactly ``config.friction`` (the bundled models give their collision
    geometry ``robot_friction`` = 1).  Adds a matching visual.  Returns the collision
    GeometryId.
    """
    if not plant.geometry_source_is_registered():
        raise ConfigError("plant is not registered with a SceneGraph; cannot add the ground")
    mu = ground_friction_for(config.friction, robot_friction)
    check_positive("size", size)
    box = Box(size, size, 1.0)
    X_WG = RigidTransform([0.0, 0.0, -0.5])
    geometry_id = plant.RegisterCollisionGeometry(
        plant.world_body(), X_WG, box, name, CoulombFriction(mu, mu)
    )
    plant.RegisterVisualGeometry(
        plant.world_body(), X_WG, box, f"{name}_visual", np.array([0.75, 0.8, 0.75, 1.0])
    )
    return geometry_id


# ----------------------------------------------------------------------------- helpers


def _instance(plant: MultibodyPlant, model_instance) -> ModelInstanceIndex:
    """The given instance, or the single non-default instance that has joints."""
    if model_instance is not None:
        return model_instance
    candidates = [
        ModelInstanceIndex(i)
        for i in range(2, plant.num_model_instances())
        if plant.GetJointIndices(ModelInstanceIndex(i))
    ]
    if len(candidates) != 1:
        names = [plant.GetModelInstanceName(i) for i in candidates]
        raise ConfigError(f"model_instance=None is ambiguous among {names}; pass one")
    return candidates[0]


def _names(indices, getter) -> list[str]:
    return [getter(i).name() for i in indices]


def _actuated_joint_map(plant: MultibodyPlant, instance: ModelInstanceIndex) -> dict:
    """joint name -> JointActuator, in actuator order."""
    # The per-instance actuator list is only available after Finalize; filter all instead.
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()]
    return {a.joint().name(): a for a in actuators if a.model_instance() == instance}


def _require(field: str, name: str, available: list[str], kind: str) -> None:
    if name not in available:
        close = difflib.get_close_matches(name, available, n=4, cutoff=0.5)
        hint = f"; close candidates: {close}" if close else f"; available: {sorted(available)}"
        raise ConfigError(f"{field}: unknown {kind} {name!r}{hint}")


def _check_sole_frames(config: RobotConfig, plant: MultibodyPlant, instance) -> None:
    context = plant.CreateDefaultContext()
    for foot_name, sole_name in zip(config.foot_bodies, config.sole_frames):
        foot = plant.GetBodyByName(foot_name, instance)
        sole = plant.GetFrameByName(sole_name, instance)
        X_FS = plant.CalcRelativeTransform(context, foot.body_frame(), sole)
        error = np.linalg.norm(X_FS.translation() - config.sole_center)
        if error > SOLE_FRAME_TOLERANCE or not _welded(plant, foot, sole.body()):
            raise ConfigError(
                f"{sole_name}: sole frame is at {X_FS.translation()} in {foot_name}, expected "
                f"the mean of sole_corners {config.sole_center} (fixed to the foot)"
            )


def _welded(plant: MultibodyPlant, body_a, body_b) -> bool:
    return any(b.index() == body_b.index() for b in plant.GetBodiesWeldedTo(body_a))

