"""Nominal posture q0 and a closed-loop standing smoke test on the bundled humanoids."""

import dataclasses
import logging
import time

import numpy as np
import pytest
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from robot_helpers import ROBOTS, make_plant

from loco_drake.robots.config import load_robot_config
from loco_drake.robots.model import (
    AddGround,
    AddHumanoid,
    actuated_joint_names,
    nominal_positions,
    validate_against_plant,
)


def _corners_world(plant, context, config) -> np.ndarray:
    corners = config.sole_corners_array.T
    return np.vstack(
        [
            plant.GetBodyByName(f).EvalPoseInWorld(context).multiply(corners).T
            for f in config.foot_bodies
        ]
    )


def test_nominal_q0_soles_on_ground(robot):
    """In q0 the 8 sole corners are at z = 0 (+-1e-6 m), the CoM projects inside the
    rectangle spanned by the two soles and lies between the feet laterally, and the
    nominal joint angles are set."""
    plant, _, instance, config = robot
    q0 = nominal_positions(plant, config, instance)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q0)
    p_WC = _corners_world(plant, context, config)
    np.testing.assert_allclose(p_WC[:, 2], 0.0, atol=1e-6)
    com = plant.CalcCenterOfMassPositionInWorld(context, [instance])
    assert p_WC[:, 0].min() < com[0] < p_WC[:, 0].max()
    left_y = p_WC[:4, 1].min()
    right_y = p_WC[4:, 1].max()
    assert right_y < com[1] < left_y
    assert 0.8 < com[2] < 1.1
    assert plant.GetJointByName("left_knee").get_angle(context) == pytest.approx(0.4)
    assert q0[6] < 0.91  # bent knees lower the pelvis below its straight-leg height


def test_nominal_q0_is_not_hand_tuned():
    """q0 follows the posture by forward kinematics: with thigh and shank tilted by +-theta
    the pelvis (hip centre) height is ankle height + leg_length cos(theta), for two
    different crouch depths, and the soles stay at z = 0."""
    plant, _, instance, config = make_plant("loco_humanoid_no_arms", ground=False)
    deeper = dict(config.nominal_posture)
    for side in ("left", "right"):
        deeper.update({f"{side}_hip_pitch": -0.4, f"{side}_knee": 0.8, f"{side}_ankle_pitch": -0.4})
    crouch = dataclasses.replace(config, nominal_posture=deeper)
    q_std = nominal_positions(plant, config, instance)
    q_crouch = nominal_positions(plant, crouch, instance)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q_crouch)
    np.testing.assert_allclose(_corners_world(plant, context, crouch)[:, 2], 0.0, atol=1e-6)
    ankle_height = -config.sole_center[2]
    assert q_std[6] == pytest.approx(ankle_height + config.leg_length * np.cos(0.2), abs=1e-9)
    assert q_crouch[6] == pytest.approx(ankle_height + config.leg_length * np.cos(0.4), abs=1e-9)


def _standing_sim(name: str, kp: float = 2000.0):
    """Discrete SAP plant (1 ms, lagged) on the ground with the plant's implicit joint PD
    holding the nominal posture."""
    config = load_robot_config(name)
    builder = DiagramBuilder()
    plant_config = MultibodyPlantConfig(time_step=1e-3, discrete_contact_approximation="lagged")
    plant, _ = AddMultibodyPlant(plant_config, builder)
    instance = AddHumanoid(plant, config)
    AddGround(plant, config)
    for index in plant.GetJointActuatorIndices():
        plant.get_joint_actuator(index).set_controller_gains(PdControllerGains(p=kp, d=kp / 20))
    plant.Finalize()
    validate_against_plant(config, plant, instance)
    names = actuated_joint_names(plant, instance)
    q_desired = [config.nominal_posture.get(n, 0.0) for n in names]
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    q0 = nominal_positions(plant, config, instance)
    plant.SetPositions(context, q0)
    plant.get_desired_state_input_port(instance).FixValue(
        context, np.concatenate([q_desired, np.zeros(len(names))])
    )
    plant.get_actuation_input_port().FixValue(context, np.zeros(plant.num_actuators()))
    return simulator, plant, context, config, q0


@pytest.mark.parametrize("name", ROBOTS)
def test_standing_pd_smoke(name, caplog):
    """With joint PD holding the nominal posture, 0.5 s of simulation keeps the pelvis
    within 2 cm of its start (no explosion, sinking or falling), only the feet touch the
    ground, no warning is logged, and it runs in well under 10 s."""
    start = time.perf_counter()
    with caplog.at_level(logging.WARNING):
        simulator, plant, context, config, q0 = _standing_sim(name)
        heights = []
        for t in np.arange(0.05, 0.5001, 0.05):
            simulator.AdvanceTo(t)
            heights.append(plant.GetPositions(context)[6])
    wall = time.perf_counter() - start
    assert [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING] == []
    q = plant.GetPositions(context)
    assert np.all(np.isfinite(q))
    assert np.max(np.abs(np.array(heights) - q0[6])) < 0.02
    assert np.linalg.norm(q[4:6] - q0[4:6]) < 0.02
    contacts = plant.get_contact_results_output_port().Eval(context)
    feet = {plant.GetBodyByName(f).index() for f in config.foot_bodies}
    touching = set()
    for i in range(contacts.num_point_pair_contacts()):
        info = contacts.point_pair_contact_info(i)
        touching |= {info.bodyA_index(), info.bodyB_index()}
    touching.discard(plant.world_body().index())
    assert touching == feet
    assert contacts.num_point_pair_contacts() == 8
    assert wall < 10.0
