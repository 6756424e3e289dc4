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
import warnings

import numpy as np
from pydrake.geometry import Box
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

from loco_drake.errors import ConfigError
from loco_drake.robots.config import RobotConfig
from loco_drake.robots.humanoid_urdf import ROBOT_FRICTION
from loco_drake.robots.ingest import (
    AddMissingActuators,
    AddMissingSoleFrames,
    make_package_map,
    prepare_urdf,
    resolve_model_file,
)
from loco_drake.tools.validation import check_positive, short_repr

#: Tolerance [m] on the sole frame origin versus the mean of the configured sole corners.
SOLE_FRAME_TOLERANCE = 1e-6


def AddHumanoid(
    plant: MultibodyPlant, config: RobotConfig, model_name: str | None = None
) -> ModelInstanceIndex:
    """Parse ``config.model_path`` into ``plant`` (before ``Finalize``) and return its instance.

    The root link (``config.pelvis_body``) gets Drake's automatic floating joint at
    ``Finalize``.  The effort limits of the actuators are set to ``config.torque_limits``
    and the velocity limits of joints to ``± config.velocity_limits`` where given (the
    model's own limits are kept for the other joints).

    Every name in ``config`` is checked against the parsed model right away (as
    :func:`validate_against_plant` does before ``Finalize``), so that a misspelt body,
    frame or joint is reported before anything looks it up.

    Args:
        plant: An unfinalized plant, registered with a SceneGraph for contact.
        config: Robot config naming the model file.
        model_name: Optional model-instance name (default: the robot name in the file);
            needed to add a second copy of the same robot.

    Raises:
        ConfigError: a missing or unparsable model file, or a name in ``config`` that the
            model lacks (naming the field, the bad name and close candidates).
    """
    if not isinstance(config, RobotConfig):
        raise ConfigError(f"config={short_repr(config)} must be a RobotConfig")
    where = config.where
    try:
        config.validate()
    except ConfigError as exc:
        raise ConfigError(f"{where}{exc}") from exc
    if plant.is_finalized():
        raise ConfigError("plant is already finalized; add the humanoid before Finalize()")
    if not config.sole_corners:
        raise ConfigError(f"{where}sole_corners=[]: load the config with load_robot_config, "
                          "which takes them from the foot's collision box, or list them")
    package_map = make_package_map(config)
    path = resolve_model_file(config, package_map)
    prepared = prepare_urdf(config, path, package_map)
    for note in prepared.notes:
        warnings.warn(f"{where}{note}", stacklevel=2)
    parser = Parser(plant, model_name) if model_name else Parser(plant)
    parser.package_map().AddMap(package_map)
    try:
        if prepared.text is None:
            instances = parser.AddModels(str(path))
        else:
            instances = parser.AddModelsFromString(prepared.text, "urdf")
    except RuntimeError as exc:
        raise ConfigError(
            f"{where}model_file={str(path)!r} cannot be loaded: {_one_line(exc)}"
        ) from exc
    if len(instances) != 1:
        raise ConfigError(
            f"{where}model_file={str(path)!r} defines {len(instances)} models; expected one robot"
        )
    (instance,) = instances
    AddMissingSoleFrames(plant, config, instance)
    AddMissingActuators(plant, config, instance, path)
    _check_names(config, plant, instance)
    names = _actuated_joint_map(plant, instance)
    for joint_name, limit in config.torque_limits.items():
        names[joint_name].set_effort_limit(float(limit))
    for joint_name, limit in config.velocity_limits.items():
        joint = plant.GetJointByName(joint_name, instance)
        n = joint.num_velocities()
        joint.set_velocity_limits(np.full(n, -float(limit)), np.full(n, float(limit)))
    return instance


def validate_against_plant(
    config: RobotConfig, plant: MultibodyPlant, model_instance: ModelInstanceIndex | None = None
) -> None:
    """Check that every name in ``config`` exists in ``plant`` (instance ``model_instance``).

    Checks bodies (pelvis, torso, feet), frames (soles), and the joints of
    ``nominal_posture`` (revolute) and ``torque_limits`` (actuated).  For a finalized plant
    it also checks that each sole frame is fixed to its foot at the mean of
    ``sole_corners`` and that the pelvis is a floating base.

    Raises:
        ConfigError: naming the field, the bad name and close candidates.
    """
    instance = _instance(plant, model_instance)
    _check_names(config, plant, instance)
    if plant.is_finalized():
        _check_sole_frames(config, plant, instance)
        _check_floating_base(config, plant, instance)


def nominal_positions(
    plant: MultibodyPlant, config: RobotConfig, model_instance: ModelInstanceIndex | None = None
) -> np.ndarray:
    """Generalized positions q0 [rad, m] of the whole plant in the nominal posture.

    Joint angles come from ``config.nominal_posture`` (others 0).  The floating base is
    upright and placed by forward kinematics so that the lowest sole corner is at z = 0 and
    the midpoint of the two sole centres is at x = y = 0.  Other model instances keep
    their default positions.  Requires a finalized plant.

    Raises:
        ConfigError: an unfinalized plant, a name in ``config`` that the plant lacks or a
            pelvis that is not a floating base.
    """
    if not plant.is_finalized():
        raise ConfigError("nominal_positions needs a finalized plant; call Finalize() first")
    instance = _instance(plant, model_instance)
    _check_names(config, plant, instance)
    _check_floating_base(config, plant, instance)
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


def model_actuated_joints(config: RobotConfig) -> list[str]:
    """Names of the actuated joints of ``config``'s model as :func:`AddHumanoid` takes it
    in (its own transmissions, or every joint with ``actuation: all_joints``)."""
    plant = MultibodyPlant(0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the notes were given when the robot was added
        instance = AddHumanoid(plant, config)
    return list(_actuated_joint_map(plant, instance))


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


def _require(field: str, name: str, available: list[str], kind: str, where: str = "") -> None:
    if name not in available:
        close = difflib.get_close_matches(name, available, n=4, cutoff=0.5)
        hint = f"; close candidates: {close}" if close else f"; available: {sorted(available)}"
        raise ConfigError(f"{where}{field}: unknown {kind} {name!r}{hint}")


def _check_names(config: RobotConfig, plant: MultibodyPlant, instance) -> None:
    """Every body, frame and joint named in ``config`` exists in ``instance`` (works
    before and after ``Finalize``)."""
    bodies = _names(plant.GetBodyIndices(instance), plant.get_body)
    frames = _names(plant.GetFrameIndices(instance), plant.get_frame)
    joints = {j.name(): j for j in map(plant.get_joint, plant.GetJointIndices(instance))}
    actuated = list(_actuated_joint_map(plant, instance))
    where = config.where
    for field in ("pelvis_body", "torso_body", "left_foot_body", "right_foot_body"):
        _require(field, getattr(config, field), bodies, "body", where)
    for field in ("left_sole_frame", "right_sole_frame"):
        _require(field, getattr(config, field), frames, "frame", where)
    revolute = [name for name, joint in joints.items() if hasattr(joint, "set_angle")]
    for name in config.nominal_posture:
        if name in joints and name not in revolute:
            raise ConfigError(
                f"{where}nominal_posture: joint {name!r} is a {joints[name].type_name()} joint; "
                f"only revolute joints take a nominal angle"
            )
        _require("nominal_posture", name, revolute, "revolute joint", where)
    for role, name in config.joint_roles.items():
        _require(f"joint_roles[{role!r}]", name, list(joints), "joint", where)
    for name in config.torque_limits:
        if name in joints and name not in actuated:
            raise ConfigError(
                f"{where}torque_limits: joint {name!r} has no actuator; actuated joints: "
                f"{sorted(actuated)}"
            )
        _require("torque_limits", name, actuated, "actuated joint", where)
    for name in config.velocity_limits:
        _require("velocity_limits", name, actuated, "actuated joint", where)
    if not plant.is_finalized():  # afterwards _check_floating_base applies
        _check_root(config, plant, instance)


def _check_root(config: RobotConfig, plant: MultibodyPlant, instance) -> None:
    """The pelvis is a root link of ``instance`` (no joint yet ends on it), so that
    ``Finalize`` gives it the floating joint."""
    inboard = {}
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        inboard[joint.child_body().index()] = joint.name()
    pelvis = plant.GetBodyByName(config.pelvis_body, instance)
    if pelvis.index() in inboard:
        roots = [plant.get_body(i).name() for i in plant.GetBodyIndices(instance)
                 if i not in inboard]
        raise ConfigError(
            f"{config.where}pelvis_body={config.pelvis_body!r} is the child of joint "
            f"{inboard[pelvis.index()]!r}, not a free root link; root links: {roots}"
        )


def _check_floating_base(config: RobotConfig, plant: MultibodyPlant, instance) -> None:
    pelvis = plant.GetBodyByName(config.pelvis_body, instance)
    if not pelvis.is_floating_base_body():
        raise ConfigError(
            f"{config.where}pelvis_body={config.pelvis_body!r} is not a floating base"
        )


def _one_line(exc: Exception, limit: int = 400) -> str:
    text = " ".join(str(exc).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _check_sole_frames(config: RobotConfig, plant: MultibodyPlant, instance) -> None:
    context = plant.CreateDefaultContext()
    for side, foot_name, sole_name in zip(("left", "right"), config.foot_bodies,
                                          config.sole_frames):
        foot = plant.GetBodyByName(foot_name, instance)
        sole = plant.GetFrameByName(sole_name, instance)
        X_FS = plant.CalcRelativeTransform(context, foot.body_frame(), sole)
        error = np.linalg.norm(X_FS.translation() - config.sole_center)
        if error > SOLE_FRAME_TOLERANCE or not _welded(plant, foot, sole.body()):
            raise ConfigError(
                f"{config.where}{side}_sole_frame={sole_name!r} is at "
                f"{X_FS.translation().round(6).tolist()} in {foot_name!r}, expected the mean "
                f"of sole_corners {config.sole_center.round(6).tolist()} (fixed to the foot)"
            )


def _welded(plant: MultibodyPlant, body_a, body_b) -> bool:
    return any(b.index() == body_b.index() for b in plant.GetBodiesWeldedTo(body_a))

