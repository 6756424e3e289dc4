"""QP weights stated for the bundled humanoid, rescaled to the controlled robot."""

import dataclasses
import re

import numpy as np
import pytest
from wbc_helpers import perturbed_state, weight_force

from loco_drake.errors import ConfigError
from loco_drake.wbc.config import REFERENCE_MASS, WbcConfig
from loco_drake.wbc.controller import WholeBodyControl
from loco_drake.wbc.inputs import ControllerInputs

#: Mass factor of the heavy twin of the bundled humanoid.
K = 2.5


def _u(sol):
    return np.concatenate((sol.torques, sol.forces))


def _heavy_twin(robot, tmp_path, k: float):
    """The bundled humanoid with every link mass and inertia, and every torque limit, times
    ``k``: its dynamics are ``k`` times the original's at equal accelerations."""
    text = robot.model_path.read_text()

    def times_k(match):
        return f'{match.group(1)}="{k * float(match.group(2))!r}"'

    text = re.sub(r'(value|ixx|ixy|ixz|iyy|iyz|izz)="([-0-9.eE+]+)"', times_k, text)
    text = re.sub(r'(effort)="([-0-9.eE+]+)"', times_k, text)
    path = tmp_path / "heavy.urdf"
    path.write_text(text)
    return dataclasses.replace(robot, model_file=str(path), source_dir=str(tmp_path),
                               torque_limits={j: k * t for j, t in robot.torque_limits.items()})


def test_the_bundled_robots_keep_their_weights(robot):
    """For the bundled humanoid (mass 70.4 kg, leg length 0.83 m) the controller applies
    the config as written."""
    config = WbcConfig()
    wbc = WholeBodyControl(robot, config)
    assert wbc.model.mass == pytest.approx(REFERENCE_MASS, rel=1e-9)
    assert wbc.config == config


def test_scaled_weights_follow_the_units_of_their_rows():
    """Force rows scale like 1/s_m², torque rows like 1/(s_m s_l)², the squared lever arm
    like s_l², the force bound like s_m; acceleration rows and gains stay."""
    config = WbcConfig()
    s_m, s_l = 0.5, 0.8
    scaled = config.scaled_to_robot(s_m * REFERENCE_MASS, s_l)
    assert scaled.com_force_weight == pytest.approx(config.com_force_weight / s_m**2)
    assert scaled.force_damping_weight == pytest.approx(config.force_damping_weight / s_m**2)
    assert scaled.com_torque_weight == pytest.approx(config.com_torque_weight / (s_m * s_l)**2)
    assert scaled.torque_damping_weight == pytest.approx(
        config.torque_damping_weight / (s_m * s_l)**2)
    assert scaled.foot_angular_scale == pytest.approx(config.foot_angular_scale * s_l**2)
    assert scaled.max_force == pytest.approx(config.max_force * s_m)
    for name in ("stance_foot_weight", "swing_foot_weight", "torso_weight", "posture_weight",
                 "swing_eigenvalue", "angular_momentum_gain"):
        assert getattr(scaled, name) == getattr(config, name), name
    off = dataclasses.replace(config, scale_to_robot=False)
    assert off.scaled_to_robot(s_m * REFERENCE_MASS, s_l) is off
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ConfigError, match="mass"):
            config.scaled_to_robot(bad, 1.0)


def test_a_heavier_twin_gets_the_same_accelerations(robot, tmp_path):
    """On a twin of the bundled humanoid with every mass, inertia and torque limit K times
    larger, the rescaled QP is the original times K: the same joint accelerations, K times
    the torques and contact forces, at random states, contacts and CoM forces. Unscaled
    weights would change the trade-off between the CoM wrench and the motion tasks."""
    heavy = _heavy_twin(robot, tmp_path, K)
    light_wbc = WholeBodyControl(robot, WbcConfig())
    heavy_wbc = WholeBodyControl(heavy, WbcConfig())
    unscaled = WholeBodyControl(heavy, WbcConfig(scale_to_robot=False))
    assert heavy_wbc.model.mass == pytest.approx(K * light_wbc.model.mass, rel=1e-9)
    rng = np.random.default_rng(7)
    na = light_wbc.model.num_actuators
    worst_unscaled = 0.0
    for contact in ((1, 1), (1, 0), (0, 1), (1, 1)):
        q, v = perturbed_state(light_wbc, rng, 0.1)
        force = weight_force(light_wbc) + rng.normal(0.0, 60.0, 3)
        light = light_wbc.compute(ControllerInputs(q, v, contact, force))
        vdot_light = light_wbc.Q @ _u(light) + light_wbc.vdot0
        heavy_sol = heavy_wbc.compute(ControllerInputs(q, v, contact, K * force))
        vdot_heavy = heavy_wbc.Q @ _u(heavy_sol) + heavy_wbc.vdot0
        assert light.success and heavy_sol.success
        np.testing.assert_allclose(vdot_heavy, vdot_light, atol=1e-5 * (1 + abs(vdot_light).max()))
        np.testing.assert_allclose(_u(heavy_sol)[:na], K * _u(light)[:na],
                                   atol=1e-5 * K * (1 + abs(_u(light)[:na]).max()))
        np.testing.assert_allclose(heavy_sol.foot_wrenches, K * light.foot_wrenches,
                                   atol=1e-5 * K * (1 + abs(light.foot_wrenches).max()))
        other = unscaled.compute(ControllerInputs(q, v, contact, K * force))
        vdot_other = unscaled.Q @ _u(other) + unscaled.vdot0
        worst_unscaled = max(worst_unscaled, abs(vdot_other - vdot_light).max())
    assert worst_unscaled > 1e-2
