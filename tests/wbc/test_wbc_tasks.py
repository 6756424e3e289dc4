"""Task kernels: orientation tracking fast path, PD laws, frame tasks, input validation."""

import dataclasses

import numpy as np
import pytest
from wbc_helpers import perturbed_state, weight_force

from loco_drake.errors import ConfigError
from loco_drake.tools.quaternions import QuaternionTrackingGains, from_axis_angle
from loco_drake.wbc.config import WbcConfig
from loco_drake.wbc.controller import WholeBodyControl, foot_reference
from loco_drake.wbc.inputs import ControllerInputs
from loco_drake.wbc.model import ControllerModel
from loco_drake.wbc.orientation import fast_orientation_acceleration
from loco_drake.wbc.tasks import orientation_acceleration


def test_fast_orientation_law_equals_the_tools_composition():
    """The scalar fast path returns the same ω̇_des as composing loco_drake.tools.quaternions
    (3.34)-(3.44), for 200 seeded random states and references (incl. antipodal flips)."""
    rng = np.random.default_rng(0)
    gains = QuaternionTrackingGains(kp=144.0, kd=24.0)
    for _ in range(200):
        q, qr = (x / np.linalg.norm(x) for x in rng.normal(size=(2, 4)))
        w, wr, wdr = rng.normal(size=(3, 3))
        a = orientation_acceleration(q, w, qr, wr, wdr, gains)
        b = fast_orientation_acceleration(q, w, qr, wr, wdr, gains.kp, gains.kd, gains.delta_sq)
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12)


def test_orientation_law_restores_a_small_tilt_like_a_pd():
    """For a small rotation error θ about x at rest the desired angular acceleration is
    ≈ -k_p θ x̂ (arc length θ/2, mapped by 4Eᵀ), and zero error at
    rest gives zero."""
    gains = QuaternionTrackingGains(kp=100.0, kd=20.0)
    theta = 1e-2
    q = from_axis_angle([1.0, 0.0, 0.0], theta)
    identity = np.array([1.0, 0.0, 0.0, 0.0])
    zero = np.zeros(3)
    wd = fast_orientation_acceleration(q, zero, identity, zero, zero, 100.0, 20.0, 1e-8)
    np.testing.assert_allclose(wd, [-100.0 * theta, 0.0, 0.0], rtol=1e-3, atol=1e-9)
    wd0 = fast_orientation_acceleration(identity, zero, identity, zero, zero, 100.0, 20.0, 1e-8)
    np.testing.assert_allclose(wd0, 0.0, atol=1e-12)
    assert gains.kp == 100.0


def test_swing_foot_task_tracks_its_reference(wbc):
    """A swing foot 2 cm below its reference gets a desired upward acceleration
    k_p · 0.02 (4.16), visible in the task vector d after removing the drift terms."""
    m = wbc.model
    q, v = m.q_nominal, np.zeros(m.num_velocities)
    wbc.model.update(q, v)
    refs = np.array([foot_reference(m.sole_positions[k] + [0.0, 0.0, 0.02],
                                    m.sole_quaternions[k]) for k in range(2)])
    wbc.assemble(ControllerInputs(q, v, (0, 1), weight_force(wbc), refs))
    rows = slice(6, 12)
    a_des = wbc.d[rows] + m.sole_jacobians[0] @ wbc.vdot0 + m.sole_bias[0]
    kp, _ = wbc.config.pd_gains(wbc.config.swing_eigenvalue)
    np.testing.assert_allclose(a_des, [0, 0, 0, 0, 0, kp * 0.02], atol=1e-9)
    assert wbc.w[9] == wbc.config.swing_foot_weight
    assert wbc.ub[wbc.layout.foot_forces(0)].max() == 0.0


def test_stance_weight_is_100x_swing_by_default():
    """The default stance-foot weight is 100x the swing-foot weight (Sec. 4.3 footnote)."""
    cfg = WbcConfig()
    assert cfg.stance_foot_weight == pytest.approx(100.0 * cfg.swing_foot_weight)


@pytest.mark.parametrize("field, value", [
    ("torso_body", "no_such_torso"), ("left_sole_frame", "no_such_sole"),
    ("right_foot_body", "rigth_foot")])
def test_unknown_frame_is_a_config_error(robot, field, value):
    """A config naming a body/frame the model lacks raises ConfigError naming it."""
    bad = dataclasses.replace(robot, **{field: value})
    with pytest.raises(ConfigError, match=value):
        ControllerModel(bad)


def test_bad_limits_and_friction_are_config_errors(robot):
    """A torque limit <= 0 or friction <= 0 raises ConfigError naming the field."""
    with pytest.raises(ConfigError, match="torque_limits"):
        dataclasses.replace(robot, torque_limits={**robot.torque_limits, "left_knee": 0.0})
    with pytest.raises(ConfigError, match="friction"):
        dataclasses.replace(robot, friction=0.0)
    with pytest.raises(ConfigError, match="friction_margin"):
        WbcConfig(friction_margin=0.0)
    with pytest.raises(ConfigError, match="swing_eigenvalue"):
        WbcConfig(swing_eigenvalue=5.0)
    with pytest.raises(ConfigError, match="solver"):
        WbcConfig(solver="gurobi")
    robot_bad = dataclasses.replace(robot)
    robot_bad.friction = -1.0  # bypassing __post_init__ is caught when the controller starts
    with pytest.raises(ConfigError, match="friction"):
        WholeBodyControl(robot_bad)


@pytest.mark.parametrize("name, kwargs", [
    ("com_force_desired", {"com_force": [0.0, np.nan, 600.0]}),
    ("torso_reference", {"torso_reference": [1.0, 0.0, 0.0, 0.0, np.nan, 0.0, 0.0]}),
    ("foot_references", {"foot_references": np.full((2, 19), np.nan)}),
    ("angular_momentum_reference", {"angular_momentum_reference": [np.inf, 0.0, 0.0]}),
])
def test_nan_reference_is_a_config_error(wbc, name, kwargs):
    """A NaN/inf reference raises ConfigError naming the input."""
    rng = np.random.default_rng(1)
    q, v = perturbed_state(wbc, rng)
    args = {"com_force": weight_force(wbc), **kwargs}
    with pytest.raises(ConfigError, match=name):
        wbc.compute(ControllerInputs(q, v, (1, 1), **args))


def test_leg_actuators_are_the_joints_from_the_pelvis_to_each_foot(wbc):
    """The model finds each leg's actuated joints on the kinematic path pelvis → foot body,
    from the hip outwards, without joint roles."""
    m = wbc.model
    for k, side in enumerate(("left", "right")):
        names = [m.joint_names[i] for i in m.leg_actuators[k]]
        assert names == [f"{side}_{j}" for j in ("hip_yaw", "hip_roll", "hip_pitch", "knee",
                                                  "ankle_pitch", "ankle_roll")]


def test_swing_leg_posture_scale_weights_only_the_swinging_legs_posture_rows(robot):
    """swing_leg_posture_scale multiplies the posture weight of the joints of a leg whose
    foot swings; the stance leg, the waist and the arms keep posture_weight, and every other
    row keeps its weight. A negative scale is a ConfigError naming the field."""
    base = WholeBodyControl(robot, WbcConfig())
    scaled = WholeBodyControl(robot, WbcConfig(swing_leg_posture_scale=0.2))
    legs = scaled.model.leg_actuators
    posture = scaled.config.posture_weight
    for contact in ((True, True), (True, False), (False, True), (False, False)):
        w, w0 = scaled._weights[contact], base._weights[contact]
        expected = w0.copy()
        for k in range(2):
            if not contact[k]:
                expected[21 + legs[k]] = 0.2 * posture
        np.testing.assert_array_equal(w, expected)
    assert np.all(base._weights[(True, False)][21:] == posture)
    with pytest.raises(ConfigError, match="swing_leg_posture_scale"):
        WbcConfig(swing_leg_posture_scale=-0.1)


def test_a_lighter_swing_leg_posture_lets_the_qp_track_a_fast_swing(robot):
    """A right leg swinging with its knee flexing at 8 rad/s (away from its limits), its
    foot reference moving with it: the posture task's damping asks that knee to stop, against the swing-foot
    task. Without the swinging leg's posture rows the QP misses the swing foot's desired
    acceleration by over 40 % less (18.3 against 10.2 m/s² on the bundled robot)."""
    residuals = {}
    for scale in (1.0, 0.0):
        wbc = WholeBodyControl(robot, WbcConfig(swing_leg_posture_scale=scale))
        m = wbc.model
        q, v = m.q_nominal.copy(), np.zeros(m.num_velocities)
        knee = m.joint_names.index("right_knee")
        v[m.v_index[knee]] = 8.0  # flexing
        m.update(q, v)
        refs = []
        for k in range(2):
            row = foot_reference(m.sole_positions[k], m.sole_quaternions[k])
            row[7:10] = m.sole_velocities[k][3:]  # the reference moves with the foot
            row[10:13] = m.sole_velocities[k][:3]
            refs.append(row)
        solution = wbc.compute(ControllerInputs(q, v, (1, 0), weight_force(wbc), np.array(refs)))
        assert solution.success
        residuals[scale] = solution.task_residuals[3]  # right foot [m/s²]
    assert residuals[0.0] < 0.6 * residuals[1.0]
