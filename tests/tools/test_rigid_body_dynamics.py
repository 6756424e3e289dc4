"""Compiled mass matrix, bias, frame Jacobians and J̇v against Drake on random states."""

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, MultibodyForces
from test_com_kinematics import _chain, _random_states

from loco_drake.errors import ConfigError
from loco_drake.robots.config import bundled_robot_names, load_robot_config
from loco_drake.robots.ingest import robots_extra_installed
from loco_drake.tools.rigid_body_dynamics import TreeDynamics
from loco_drake.wbc.model import ControllerModel

#: Every term the whole-body QP reads from the model.
MODEL_TERMS = ("M", "bias", "corner_jacobians", "corner_positions", "task_jacobian",
               "task_bias", "task_velocity", "sole_positions", "sole_quaternions",
               "torso_quaternion", "com", "angular_momentum")

IMPORTED = {"talos", "g1"}  # meshes from the robots extra


def _robots():
    for name in bundled_robot_names():
        marks = ([pytest.mark.skipif(not robots_extra_installed(),
                                     reason="needs the robots extra")]
                 if name in IMPORTED else [])
        yield pytest.param(name, marks=marks)


def _random_robot_states(model, count, seed):
    """Random unit quaternion, base position, joint angles within ±1.5 rad and velocities
    of a few rad/s (large enough for every velocity-product term to matter)."""
    rng = np.random.default_rng(seed)
    q0 = model.plant.GetPositions(model.context).copy()
    for _ in range(count):
        q = q0.copy()
        quat = rng.normal(size=4)
        q[:4] = quat / np.linalg.norm(quat)
        q[4:7] = rng.normal(size=3)
        q[7:] = rng.uniform(-1.5, 1.5, size=len(q) - 7)
        yield q, 3.0 * rng.normal(size=model.num_velocities)


@pytest.mark.parametrize("robot", list(_robots()))
def test_controller_model_terms_match_drake(robot):
    """Every term of the compiled controller model equals Drake's calls to 1e-10 (relative
    to the term's scale) on 20 random states of each bundled robot."""
    config = load_robot_config(robot)
    compiled, drake = ControllerModel(config), ControllerModel(config, compiled=False)
    assert compiled.uses_compiled_dynamics and not drake.uses_compiled_dynamics
    for q, v in _random_robot_states(drake, 20, seed=7):
        compiled.update(q, v)
        drake.update(q, v)
        for name in MODEL_TERMS:
            expected = np.asarray(getattr(drake, name))
            scale = max(1.0, float(np.abs(expected).max()))
            np.testing.assert_allclose(getattr(compiled, name), expected, rtol=0,
                                       atol=1e-10 * scale, err_msg=f"{robot}: {name}")


def _drake_terms(plant, context, x, body, point):
    plant.SetPositionsAndVelocities(context, x)
    forces = MultibodyForces(plant)
    plant.CalcForceElementsContribution(context, forces)
    bias = plant.CalcInverseDynamics(context, np.zeros(plant.num_velocities()), forces)
    frame, world, kv = body.body_frame(), plant.world_frame(), JacobianWrtVariable.kV
    J = plant.CalcJacobianSpatialVelocity(context, kv, frame, point, world, world)
    Jdv = plant.CalcBiasSpatialAcceleration(context, kv, frame, point, world,
                                            world).get_coeffs()
    p = plant.CalcPointsPositions(context, frame, point, world).ravel()
    return plant.CalcMassMatrix(context), bias, J, Jdv, p


def test_offset_frames_weld_prismatic_damping_and_reflected_inertia_match_drake():
    """A chain hanging from the world with joint frames off the body origins, a weld, a
    prismatic joint, viscous joint damping and an actuator's reflected inertia: M, bias
    (damping included, as in Drake's force elements), a point's Jacobian and J̇v."""
    plant = MultibodyPlant(0.0)
    instance = _chain(plant, "chain", ["revolute", "weld", "prismatic", "revolute"])
    for index in plant.GetJointIndices(instance):
        joint = plant.get_joint(index)
        if joint.num_velocities() > 0:
            joint.set_default_damping(0.7)
    actuator = plant.AddJointActuator("motor", plant.GetJointByName("chain_joint0"))
    actuator.set_default_rotor_inertia(0.01)
    actuator.set_default_gear_ratio(10.0)
    plant.Finalize()
    point = np.array([0.1, -0.2, 0.05])
    body = plant.GetBodyByName("chain_link3")
    dynamics = TreeDynamics(plant, instance, [(body.name(), point)])
    context = plant.CreateDefaultContext()
    nq = plant.num_positions()
    for x in _random_states(plant, instance, 20, seed=4):
        dynamics.update(x[:nq], x[nq:])
        M, bias, J, Jdv, p = _drake_terms(plant, context, x, body, point)
        np.testing.assert_allclose(dynamics.M, M, atol=1e-12)
        np.testing.assert_allclose(dynamics.bias, bias, atol=1e-12)
        np.testing.assert_allclose(dynamics.frame_jacobians[0], J, atol=1e-12)
        np.testing.assert_allclose(dynamics.frame_bias[0], Jdv, atol=1e-12)
        np.testing.assert_allclose(dynamics.frame_positions[0], p, atol=1e-12)
    assert M[0, 0] > 1.0  # the reflected inertia 0.01 × 10² is in it


def test_mass_matrix_is_symmetric_positive_definite_and_gives_the_kinetic_energy():
    """½ vᵀ M v equals Drake's kinetic energy, and M is symmetric positive definite."""
    config = load_robot_config("loco_humanoid")
    model = ControllerModel(config)
    plant, context = model.plant, model.context
    for q, v in _random_robot_states(model, 5, seed=3):
        model.update(q, v)
        plant.SetPositions(context, q)
        plant.SetVelocities(context, v)
        np.testing.assert_allclose(0.5 * v @ model.M @ v, plant.CalcKineticEnergy(context),
                                   rtol=1e-12)
        np.testing.assert_array_equal(model.M, model.M.T)
        assert np.linalg.eigvalsh(model.M).min() > 0.0


def test_unsupported_trees_are_config_errors():
    """A ball joint, a plant holding more than the robot and an unknown frame body raise,
    so that the controller model falls back to Drake."""
    plant = MultibodyPlant(0.0)
    instance = _chain(plant, "ball", ["revolute", "ball"])
    plant.Finalize()
    with pytest.raises(ConfigError, match="ball_rpy"):
        TreeDynamics(plant, instance, [])
    plant = MultibodyPlant(0.0)
    instance = _chain(plant, "one", ["revolute"])
    _chain(plant, "other", ["revolute"])
    plant.Finalize()
    with pytest.raises(ConfigError, match="robot alone"):
        TreeDynamics(plant, instance, [])
    plant = MultibodyPlant(0.0)
    instance = _chain(plant, "chain", ["revolute"])
    plant.Finalize()
    with pytest.raises(ConfigError, match="'nowhere'"):
        TreeDynamics(plant, instance, [("nowhere", np.zeros(3))])
