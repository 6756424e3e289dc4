"""Compiled CoM kinematics against Drake's CalcCenterOfMass* on random states."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    BallRpyJoint,
    FixedOffsetFrame,
    PrismaticJoint,
    RevoluteJoint,
    SpatialInertia,
    UnitInertia,
    WeldJoint,
)

from loco_drake.errors import ConfigError
from loco_drake.robots.config import load_robot_config
from loco_drake.robots.model import AddHumanoid
from loco_drake.tools.com_kinematics import CenterOfMassKinematics


def _drake_com_state(plant, context, instance, x):
    plant.SetPositionsAndVelocities(context, instance, x)
    return np.concatenate([plant.CalcCenterOfMassPositionInWorld(context, [instance]),
                           plant.CalcCenterOfMassTranslationalVelocityInWorld(context,
                                                                              [instance])])


def _random_states(plant, instance, count, seed=0):
    rng = np.random.default_rng(seed)
    nq, nv = plant.num_positions(instance), plant.num_velocities(instance)
    for _ in range(count):
        x = rng.normal(size=nq + nv)
        if plant.HasUniqueFloatingBaseBody(instance):
            x[:4] /= np.linalg.norm(x[:4])
        yield x


def _assert_matches_drake(plant, instance, seed):
    """The compiled CoM state equals Drake's (1e-12) on 30 random states; the kinematics."""
    kinematics = CenterOfMassKinematics(plant, instance)
    context = plant.CreateDefaultContext()
    for x in _random_states(plant, instance, 30, seed=seed):
        np.testing.assert_allclose(kinematics.com_state(x),
                                   _drake_com_state(plant, context, instance, x), atol=1e-12)
    return kinematics


@pytest.mark.parametrize("robot", ["loco_humanoid", "loco_humanoid_no_arms"])
def test_humanoid_com_state_matches_drake(robot):
    plant = MultibodyPlant(0.0)
    instance = AddHumanoid(plant, load_robot_config(robot))
    plant.Finalize()
    kinematics = _assert_matches_drake(plant, instance, seed=0)
    assert kinematics.mass == pytest.approx(
        plant.CalcTotalMass(plant.CreateDefaultContext(), [instance]))


def _frame(plant, body, X, name):
    """A frame fixed on ``body`` at pose ``X`` (for joint frames off the body origin)."""
    return plant.AddFrame(FixedOffsetFrame(name, body.body_frame(), X))


def _chain(plant, name, joint_kinds):
    """A chain of boxes from the world, one joint of each kind, every joint frame offset
    from its body's origin."""
    instance = plant.AddModelInstance(name)
    parent = plant.world_body()
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    for i, kind in enumerate(joint_kinds):
        mass = 1.0 + i
        body = plant.AddRigidBody(f"{name}_link{i}", instance, SpatialInertia.MakeFromCentralInertia(
            mass, [0.1, -0.05 * i, 0.2], UnitInertia.SolidBox(0.1, 0.2, 0.3) * mass))
        F = _frame(plant, parent, RigidTransform(RollPitchYaw(0.3, -0.2 * i, 0.1),
                                                 [0.1, 0.2 * i, -0.3]), f"{name}_F{i}")
        M = _frame(plant, body, RigidTransform(RollPitchYaw(-0.1, 0.4, 0.2 * i),
                                               [0.05, -0.1, 0.15]), f"{name}_M{i}")
        joint_name = f"{name}_joint{i}"
        if kind == "revolute":
            plant.AddJoint(RevoluteJoint(joint_name, F, M, axis))
        elif kind == "prismatic":
            plant.AddJoint(PrismaticJoint(joint_name, F, M, [0.0, 0.6, 0.8]))
        elif kind == "weld":
            plant.AddJoint(WeldJoint(joint_name, F, M, RigidTransform([0.0, 0.1, 0.2])))
        elif kind == "ball":
            plant.AddJoint(BallRpyJoint(joint_name, F, M))
        parent = body
    return instance


def test_offset_frames_weld_and_prismatic_joints_match_drake():
    """Joint frames off the body origins, a weld, a prismatic joint and a free root."""
    plant = MultibodyPlant(0.0)
    instance = _chain(plant, "chain", ["revolute", "weld", "prismatic", "revolute"])
    plant.Finalize()
    _assert_matches_drake(plant, instance, seed=1)


def test_floating_root_with_offset_children_matches_drake():
    plant = MultibodyPlant(0.0)
    instance = plant.AddModelInstance("free")
    inertia = SpatialInertia.MakeFromCentralInertia(2.0, [0.1, 0.0, -0.2],
                                                    UnitInertia.SolidBox(0.1, 0.2, 0.3) * 2.0)
    root = plant.AddRigidBody("root", instance, inertia)
    child = plant.AddRigidBody("child", instance, inertia)
    plant.AddJoint(RevoluteJoint(
        "hinge", _frame(plant, root, RigidTransform([0.2, 0.1, 0.0]), "F"),
        _frame(plant, child, RigidTransform(RollPitchYaw(0.2, 0.0, 0.5), [0.0, 0.0, 0.3]), "M"),
        [0.0, 1.0, 0.0]))
    plant.Finalize()  # root gets the automatic quaternion floating joint
    _assert_matches_drake(plant, instance, seed=2)


def test_unsupported_joint_is_a_config_error():
    plant = MultibodyPlant(0.0)
    instance = _chain(plant, "ball", ["ball"])
    plant.Finalize()
    with pytest.raises(ConfigError, match="ball_rpy"):
        CenterOfMassKinematics(plant, instance)


def test_wrong_state_size_is_a_config_error():
    plant = MultibodyPlant(0.0)
    instance = AddHumanoid(plant, load_robot_config("loco_humanoid"))
    plant.Finalize()
    kinematics = CenterOfMassKinematics(plant, instance)
    n = plant.num_positions(instance) + plant.num_velocities(instance)
    with pytest.raises(ConfigError, match=rf"state has shape \({n - 1},\), expected \({n},\)"):
        kinematics.com_state(np.zeros(n - 1))
    with pytest.raises(ConfigError, match="out has shape"):
        kinematics.com_state(np.zeros(n), out=np.zeros(3))


def test_unfinalized_plant_is_a_config_error():
    plant = MultibodyPlant(0.0)
    instance = plant.AddModelInstance("empty")
    with pytest.raises(ConfigError, match="finalized"):
        CenterOfMassKinematics(plant, instance)


def test_com_state_system_falls_back_to_drake_for_other_joints():
    """The system gives the same CoM state through Drake when the kernel cannot be used."""
    from loco_drake.systems.com_state import CenterOfMassState

    plant = MultibodyPlant(0.0)
    instance = _chain(plant, "ball", ["revolute", "ball"])
    plant.Finalize()
    system = CenterOfMassState(plant, instance)
    assert not system.uses_compiled_kinematics
    context = system.CreateDefaultContext()
    x = next(_random_states(plant, instance, 1, seed=3))
    system.get_input_port().FixValue(context, x)
    expected = _drake_com_state(plant, plant.CreateDefaultContext(), instance, x)
    np.testing.assert_allclose(system.get_output_port().Eval(context), expected, atol=1e-12)


@pytest.mark.parametrize("robot", ["loco_humanoid", "g1"])
def test_frame_points_match_drake(robot):
    """``frame_points`` gives each sole frame's origin and its velocity in the world as
    Drake's ``CalcPoseInWorld`` and ``CalcSpatialVelocityInWorld`` do (1e-12)."""
    config = load_robot_config(robot)
    plant = MultibodyPlant(0.0)
    instance = AddHumanoid(plant, config)
    plant.Finalize()
    frames = [plant.GetFrameByName(name, instance) for name in config.sole_frames]
    # g1's soles are off their ankle body's origin (the offset is exercised), the bundled
    # humanoid's are bodies of their own
    offset = any(not np.allclose(f.GetFixedPoseInBodyFrame().translation(), 0.0)
                 for f in frames)
    assert offset == (robot == "g1")
    points = CenterOfMassKinematics(plant, instance).frame_points(plant, frames)
    context = plant.CreateDefaultContext()
    for x in _random_states(plant, instance, 20, seed=3):
        positions, velocities = points(x)
        plant.SetPositionsAndVelocities(context, instance, x)
        for k, frame in enumerate(frames):
            np.testing.assert_allclose(positions[k], frame.CalcPoseInWorld(context)
                                       .translation(), atol=1e-12)
            np.testing.assert_allclose(velocities[k], frame.CalcSpatialVelocityInWorld(
                context).translational(), atol=1e-12)


def test_frame_points_outside_the_instance_is_a_config_error():
    plant = MultibodyPlant(0.0)
    config = load_robot_config("loco_humanoid")
    instance = AddHumanoid(plant, config)
    other = _chain(plant, "other", ["revolute"])
    plant.Finalize()
    kinematics = CenterOfMassKinematics(plant, instance)
    link = plant.GetBodyByName("other_link0", other)
    with pytest.raises(ConfigError, match="outside the model instance"):
        kinematics.frame_points(plant, [link.body_frame()])
