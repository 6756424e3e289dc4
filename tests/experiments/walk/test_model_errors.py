"""Model and world errors of the walking experiment: the simulated plant's inertias, the
floor and the measured state differ from the controller's model, and a walk survives mild
errors of each kind."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from loco_drake.errors import ConfigError
from loco_drake.experiments.base import run_experiment
from loco_drake.experiments.model_errors import (
    ModelErrorsConfig,
    StateNoiseConfig,
    erroneous_inertia,
    floor_height_at,
    floor_pose,
    state_noise_std,
)
from loco_drake.experiments.registry import get_experiment
from loco_drake.experiments.walk.diagram import MakeWalkingDiagram
from loco_drake.systems.state_noise import AdditiveStateNoise

WALK = get_experiment("walk")


def _config(**errors):
    return WALK.make_config("flat", footsteps={"num_steps": 4}, errors=errors)


@pytest.mark.parametrize("errors, named", [
    ({"mass_scale": 0.0}, "errors.mass_scale=0.0"),
    ({"torso_mass": float("nan")}, "errors.torso_mass=nan"),
    ({"torso_com_offset": [0.0, 0.0]}, "errors.torso_com_offset"),
    ({"friction": -0.5}, "errors.friction=-0.5"),
    ({"floor_tilt": [0.0, 20.0]}, r"errors.floor_tilt\[1\]=20.0"),
    ({"floor_height": float("inf")}, "errors.floor_height=inf"),
    ({"controller_delay_steps": 11}, "errors.controller_delay_steps=11"),
    ({"controller_delay_steps": -1}, "errors.controller_delay_steps=-1"),
    ({"state_noise": {"velocity_std": -1.0}}, "errors.state_noise.velocity_std=-1.0"),
    ({"state_noise": {"seed": -2}}, "errors.state_noise.seed=-2"),
])
def test_invalid_errors_are_named(errors, named):
    """Every invalid model error raises ConfigError naming its dotted field and value."""
    with pytest.raises(ConfigError, match=named):
        _config(**errors)


def test_floor_errors_on_a_non_flat_plan_are_refused():
    """The floor errors replace flat ground only: on stairs they are named, not ignored."""
    config = WALK.make_config("stairs", errors={"floor_height": 0.01})
    with pytest.raises(ConfigError, match="flat ground only"):
        MakeWalkingDiagram(config)


def test_erroneous_inertia_scales_mass_and_central_inertia_and_shifts_the_com():
    """m' = s m + Δm, c' = c + Δc, I' = (m'/m) I_c; a mass that would not stay > 0 is named."""
    inertia = np.diag([0.1, 0.2, 0.3])
    mass, com, central = erroneous_inertia(10.0, [0.0, 0.0, 0.1], inertia, 1.1, 2.0,
                                           [0.01, 0.0, -0.02])
    assert mass == pytest.approx(13.0)
    np.testing.assert_allclose(com, [0.01, 0.0, 0.08])
    np.testing.assert_allclose(central, 1.3 * inertia)
    with pytest.raises(ConfigError, match="must stay > 0"):
        erroneous_inertia(1.0, [0.0, 0.0, 0.0], inertia, 1.0, -1.0)


def _initialized(config):
    built = MakeWalkingDiagram(config)
    simulator = Simulator(built.diagram)
    WALK.configure_simulator(config, built, simulator)
    return built, simulator.get_mutable_context()


def test_inertia_errors_change_the_simulation_only():
    """With ±mass errors the simulation's plant Context has the scaled total mass, the
    added torso mass and the shifted torso CoM; the plant's defaults, which the controller
    side and the CoM estimate are built from, stay nominal."""
    nominal, nominal_root = _initialized(_config())
    errors = {"mass_scale": 1.1, "torso_mass": 2.0, "torso_com_offset": [0.02, -0.01, 0.03]}
    built, root = _initialized(_config(**errors))
    plant, instance = built.plant, built.robot_instance
    context = plant.GetMyContextFromRoot(root)
    default = plant.CreateDefaultContext()
    m0 = nominal.plant.CalcTotalMass(nominal.plant.GetMyContextFromRoot(nominal_root),
                                     [nominal.robot_instance])
    assert plant.CalcTotalMass(default, [instance]) == pytest.approx(m0)
    assert plant.CalcTotalMass(context, [instance]) == pytest.approx(1.1 * m0 + 2.0)
    torso = plant.GetBodyByName(built.robot_config.torso_body, instance)
    com0 = torso.CalcCenterOfMassInBodyFrame(default)
    np.testing.assert_allclose(torso.CalcCenterOfMassInBodyFrame(context) - com0,
                               [0.02, -0.01, 0.03], atol=1e-12)


def test_the_erroneous_floor_is_raised_and_tilted_and_the_robot_starts_on_it():
    """floor_height_at follows the tilted plane of floor_pose; the robot starts with its
    soles on that floor (lifted by the floor height under the pelvis)."""
    errors = ModelErrorsConfig(floor_height=0.02, floor_tilt=[2.0, -3.0])
    X_WF = floor_pose(errors)
    for xy in ([0.0, 0.0], [1.0, -0.5], [-2.0, 3.0]):
        z = floor_height_at(errors, xy)
        offset = np.array([xy[0], xy[1], z]) - X_WF.translation()
        assert offset @ X_WF.rotation().matrix()[:, 2] == pytest.approx(0.0, abs=1e-12)
    built, root = _initialized(_config(floor_height=0.02, floor_tilt=[2.0, -3.0],
                                       friction=0.6))
    nominal, nominal_root = _initialized(_config())
    plant0, context0 = nominal.plant, nominal.plant.GetMyContextFromRoot(nominal_root)
    pelvis_xy = plant0.EvalBodyPoseInWorld(context0, plant0.GetBodyByName(
        nominal.robot_config.pelvis_body, nominal.robot_instance)).translation()[:2]
    lift = floor_height_at(errors, pelvis_xy)
    assert lift > 0.0
    for frame in built.robot_config.sole_frames:
        sole = built.plant.GetFrameByName(frame, built.robot_instance).CalcPoseInWorld(
            built.plant.GetMyContextFromRoot(root)).translation()
        sole0 = plant0.GetFrameByName(frame, nominal.robot_instance).CalcPoseInWorld(
            context0).translation()
        assert sole[2] - sole0[2] == pytest.approx(lift)
        np.testing.assert_allclose(sole[:2], sole0[:2])


def test_state_noise_statistics_seed_and_pass_through():
    """AdditiveStateNoise adds N(0, std²) drawn every period: zero-std entries pass
    unchanged, the sample statistics match, and the same seed gives the same noise."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource, VectorLogSink

    def run(seed):
        builder = DiagramBuilder()
        source = builder.AddSystem(ConstantVectorSource([1.0, 2.0, 3.0]))
        noise = builder.AddSystem(AdditiveStateNoise([0.0, 0.5, 2.0], 0.01, seed))
        sink = builder.AddSystem(VectorLogSink(3, 0.01))
        builder.Connect(source.get_output_port(), noise.GetInputPort("state"))
        builder.Connect(noise.GetOutputPort("measured_state"), sink.get_input_port())
        diagram = builder.Build()
        simulator = Simulator(diagram)
        simulator.AdvanceTo(40.0)
        return sink.FindLog(simulator.get_context()).data()[:, 5:]

    data = run(3)
    np.testing.assert_array_equal(data[0], 1.0)
    np.testing.assert_allclose(data[1:].mean(axis=1), [2.0, 3.0], atol=0.15)
    np.testing.assert_allclose(data[1:].std(axis=1), [0.5, 2.0], rtol=0.1)
    np.testing.assert_array_equal(run(3), data)
    assert not np.array_equal(run(4), data)
    with pytest.raises(ValueError, match="std="):
        AdditiveStateNoise([-1.0], 0.01)


def test_state_noise_spares_the_floating_base_quaternion():
    """The position noise is 0 on the 4 quaternion entries of the floating base."""
    built = MakeWalkingDiagram(_config(state_noise={"position_std": 1e-3,
                                                    "velocity_std": 1e-2}))
    plant, instance = built.plant, built.robot_instance
    std = state_noise_std(plant, instance, StateNoiseConfig(position_std=1e-3,
                                                            velocity_std=1e-2))
    nq = plant.num_positions(instance)
    pelvis = plant.GetBodyByName(built.robot_config.pelvis_body, instance)
    assert pelvis.has_quaternion_dofs()
    zero = np.flatnonzero(std[:nq] == 0.0)
    assert len(zero) == 4 and np.all(std[nq:] == 1e-2)
    assert np.count_nonzero(std[:nq] == 1e-3) == nq - 4


def test_the_delayed_state_starts_at_the_initial_state_and_lags_whole_periods():
    """With controller_delay_steps 2 the measured state at t = 0 is the initial state (not
    Drake's zero buffer), and after a few ticks it equals the plant state of two control
    periods before."""
    config = _config(controller_delay_steps=2)
    built, root = _initialized(config)
    plant, instance = built.plant, built.robot_instance
    port = built.measured_state.port
    x0 = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(root), instance)
    np.testing.assert_array_equal(port.Eval(built.measured_state.delay.GetMyContextFromRoot(
        root)), x0)
    simulator = Simulator(built.diagram, root)
    simulator.Initialize()
    period = config.simulation.controller_period
    states = []
    for k in range(1, 8):
        simulator.AdvanceTo(k * period + 1e-9)
        states.append(plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(root),
                                                      instance).copy())
    measured = port.Eval(built.measured_state.delay.GetMyContextFromRoot(root))
    np.testing.assert_allclose(measured, states[-3], atol=1e-12)
    assert not np.allclose(states[-1], states[-3])


@pytest.mark.slow
def test_a_walk_survives_mild_errors_of_every_kind():
    """A 4-step walk with +10 % link masses, 3 kg and 2 cm more on the torso, 0.6 friction,
    a 1 cm higher floor tilted 1° in roll and pitch, 2 periods of delay and state noise
    completes every step without falling, its DCM error RMS under 5 cm."""
    config = _config(mass_scale=1.1, torso_mass=3.0, torso_com_offset=[0.02, 0.0, 0.0],
                     friction=0.6, floor_height=0.01, floor_tilt=[1.0, 1.0],
                     controller_delay_steps=2,
                     state_noise={"position_std": 1e-4, "velocity_std": 1e-3, "seed": 3})
    metrics = run_experiment(WALK, config, html=False, progress=False).metrics
    assert metrics["completed"] and not metrics["fell"]
    assert metrics["steps_completed"] == metrics["steps_planned"]
    assert metrics["dcm_error_rms_m"] < 0.05
