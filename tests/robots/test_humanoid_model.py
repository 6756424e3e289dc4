"""Tests of the bundled humanoid URDFs: parsing, mass properties, actuation, geometry."""

import logging

import numpy as np
import pytest
from pydrake.geometry import Box, Cylinder, Role, Sphere
from robot_helpers import ROBOTS, make_plant, strict_parse

from loco_drake.robots.config import load_robot_config
from loco_drake.robots.humanoid_urdf import SOLE_SPHERE_RADIUS, make_humanoid_urdf


@pytest.mark.parametrize("name", ROBOTS)
def test_parses_without_warnings(name, caplog):
    """Drake parses the model in strict mode (warnings are errors) and logs no warning, also
    when the plant with its ground and the scene graph create their contexts."""
    config = load_robot_config(name)
    with caplog.at_level(logging.WARNING):
        strict_parse(str(config.model_path))
        plant, scene_graph, _, _ = make_plant(name)
        plant.CreateDefaultContext()
        scene_graph.CreateDefaultContext()
    assert [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING] == []


@pytest.mark.parametrize(
    "with_arms, name", [(True, "loco_humanoid"), (False, "loco_humanoid_no_arms")]
)
def test_committed_urdf_matches_generator(with_arms, name):
    """The committed URDF equals the output of its generator (no hand edits drift)."""
    config = load_robot_config(name)
    assert config.model_path.read_text() == make_humanoid_urdf(with_arms)


def _top_z(shape, X_WG) -> float:
    """Highest world z [m] of an axis-aligned primitive."""
    z = X_WG.translation()[2]
    if isinstance(shape, Sphere):
        return z + shape.radius()
    if isinstance(shape, Box):
        return z + 0.5 * shape.depth()
    if isinstance(shape, Cylinder):
        return z + 0.5 * shape.length()
    raise AssertionError(f"unexpected shape {shape}")


def test_mass_and_height(robot):
    """Total mass is 60-80 kg; standing height (sole to head top, zero config) 1.6-1.8 m;
    both models weigh the same (arms lumped into the torso)."""
    plant, scene_graph, instance, _ = robot
    context = plant.CreateDefaultContext()
    assert 60.0 <= plant.CalcTotalMass(context, [instance]) <= 80.0
    inspector = scene_graph.model_inspector()
    tops, bottoms = [], []
    for body_index in plant.GetBodyIndices(instance):
        body = plant.get_body(body_index)
        X_WB = body.EvalPoseInWorld(context)
        for gid in plant.GetVisualGeometriesForBody(body):
            X_WG = X_WB @ inspector.GetPoseInFrame(gid)
            tops.append(_top_z(inspector.GetShape(gid), X_WG))
            bottoms.append(2.0 * X_WG.translation()[2] - tops[-1])
    height = max(tops) - min(bottoms)
    assert 1.6 <= height <= 1.8, height
    assert plant.CalcTotalMass(context, [instance]) == pytest.approx(70.4, abs=1e-9)


def test_inertias_physically_valid_and_human_like(robot):
    """Every link's spatial inertia is physically valid; thigh ~7 kg, shank ~3.5 kg."""
    plant, _, instance, _ = robot
    for body_index in plant.GetBodyIndices(instance):
        body = plant.get_body(body_index)
        assert body.default_spatial_inertia().IsPhysicallyValid(), body.name()
    for side in ("left", "right"):
        assert plant.GetBodyByName(f"{side}_thigh").default_mass() == pytest.approx(7.0)
        assert plant.GetBodyByName(f"{side}_shank").default_mass() == pytest.approx(3.5)


def test_one_actuator_per_revolute_joint(robot):
    """Every non-fixed joint except the floating base has exactly one actuator; legs have
    6 joints in the order hip yaw, roll, pitch, knee, ankle pitch, roll."""
    plant, _, instance, _ = robot
    actuated = [
        plant.get_joint_actuator(i).joint().name() for i in plant.GetJointActuatorIndices(instance)
    ]
    movable = [
        plant.get_joint(i).name()
        for i in plant.GetJointIndices(instance)
        if plant.get_joint(i).num_velocities() > 0
        and plant.get_joint(i).type_name() != "quaternion_floating"
    ]
    assert sorted(actuated) == sorted(movable)
    assert len(set(actuated)) == len(actuated)
    assert plant.num_actuated_dofs() == plant.num_velocities() - 6
    leg = ["hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"]
    for side in ("left", "right"):
        names = [a for a in actuated if a.startswith(side) and any(a.endswith(j) for j in leg)]
        assert names == [f"{side}_{j}" for j in leg]


def test_limits_realistic(robot):
    """Effort limits: hips/knees 100-200 N m, ankles 80-100 N m, arms 40 N m; leg velocity
    limits 10 rad/s; the knee only bends one way (lower position limit 0)."""
    plant, _, instance, _ = robot
    for i in plant.GetJointActuatorIndices(instance):
        actuator = plant.get_joint_actuator(i)
        name, effort = actuator.joint().name(), actuator.effort_limit()
        if "hip" in name or "knee" in name:
            assert 100.0 <= effort <= 200.0, name
        elif "ankle" in name:
            assert 80.0 <= effort <= 100.0, name
        elif "shoulder" in name or "elbow" in name:
            assert effort == pytest.approx(40.0), name
    for side in ("left", "right"):
        knee = plant.GetJointByName(f"{side}_knee")
        assert knee.position_lower_limits()[0] == 0.0 and knee.position_upper_limits()[0] > 2.0
        assert plant.GetJointByName(f"{side}_hip_pitch").velocity_upper_limits()[0] == 10.0


def test_foot_collision_is_four_sole_spheres(robot):
    """Each foot collides only through 4 small spheres whose lowest points are the config's
    sole corners; other links have collision geometry; the robot never collides with itself."""
    plant, scene_graph, _, config = robot
    inspector = scene_graph.model_inspector()
    for foot in config.foot_bodies:
        ids = plant.GetCollisionGeometriesForBody(plant.GetBodyByName(foot))
        assert len(ids) == 4
        lowest = []
        for gid in ids:
            shape = inspector.GetShape(gid)
            assert isinstance(shape, Sphere) and shape.radius() <= 0.01
            lowest.append(inspector.GetPoseInFrame(gid).translation() - [0, 0, shape.radius()])
        np.testing.assert_allclose(
            sorted(map(tuple, lowest)), sorted(map(tuple, config.sole_corners_array)), atol=1e-12
        )
        size = np.ptp(config.sole_corners_array, axis=0)
        np.testing.assert_allclose(size[:2], [0.22, 0.10], atol=1e-12)
    for name in ("pelvis", "torso", "left_thigh", "right_shank"):
        assert plant.GetCollisionGeometriesForBody(plant.GetBodyByName(name)), name
    ground = {
        g for g in inspector.GetAllGeometryIds(Role.kProximity)
        if inspector.GetFrameId(g) == plant.GetBodyFrameIdOrThrow(plant.world_body().index())
    }
    pairs = inspector.GetCollisionCandidates()
    assert pairs and all(a in ground or b in ground for a, b in pairs)
    assert SOLE_SPHERE_RADIUS <= 0.01


def test_joint_sign_conventions():
    """Forward kinematics matches the documented conventions: positive hip pitch swings the
    foot backward, positive knee bends it backward (natural), positive left hip roll moves
    the foot left, negative ankle pitch lifts the toes, positive elbow flexes forward."""
    plant, _, _, config = make_plant("loco_humanoid", ground=False)

    def point(joint: str, angle: float, body: str, p_B=(0.0, 0.0, 0.0)) -> np.ndarray:
        context = plant.CreateDefaultContext()
        plant.GetJointByName(joint).set_angle(context, angle)
        return plant.GetBodyByName(body).EvalPoseInWorld(context).multiply(np.asarray(p_B))

    ankle0 = point("left_knee", 0.0, "left_foot")
    assert point("left_hip_pitch", 0.3, "left_foot")[0] < ankle0[0] - 0.1
    assert point("left_knee", 0.3, "left_foot")[0] < ankle0[0] - 0.05
    assert point("left_hip_roll", 0.3, "left_foot")[1] > ankle0[1] + 0.1
    assert point("right_hip_roll", 0.3, "right_foot")[1] > -0.09 + 0.1
    toe = config.sole_corners_array[0]
    assert point("left_ankle_pitch", -0.3, "left_foot", toe)[2] > point(
        "left_ankle_pitch", 0.0, "left_foot", toe
    )[2] + 0.03
    hand = (0.0, 0.0, -0.26)
    assert point("left_elbow", 0.5, "left_forearm", hand)[0] > 0.1


def test_zero_configuration_stands_straight(robot):
    """At zero configuration every sole corner of both feet lies at the same height, 0.91 m
    below the pelvis origin, and both feet are level (foot frames aligned with the pelvis)."""
    plant, _, _, config = robot
    context = plant.CreateDefaultContext()
    for foot in config.foot_bodies:
        X_WF = plant.GetBodyByName(foot).EvalPoseInWorld(context)
        np.testing.assert_allclose(X_WF.rotation().matrix(), np.eye(3), atol=1e-12)
        z = X_WF.multiply(config.sole_corners_array.T)[2]
        np.testing.assert_allclose(z, -0.91, atol=1e-12)
