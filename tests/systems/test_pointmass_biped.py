"""Tests of the point-mass biped plant and its leg-force kernel."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from loco_drake.errors import ConfigError
from loco_drake.systems.pointmass_biped import (
    AddPointMassBiped,
    PointMassBiped,
    PointMassBipedParams,
    point_foot_leg_forces,
)

G = 9.81


def _build(feet, contact, force_desired, x0, external_force=None, velocity_change=None,
           params=None):
    """A diagram of the plant fed by constant sources (velocity_change may be a system)."""
    builder = DiagramBuilder()
    plant = AddPointMassBiped(builder, params or PointMassBipedParams(), x0)
    for name, value in (("foot_positions", feet), ("contact", contact),
                        ("leg_force_desired", force_desired), ("external_force", external_force)):
        if value is not None:
            src = builder.AddSystem(ConstantVectorSource(np.asarray(value, float)))
            builder.Connect(src.get_output_port(), plant.GetInputPort(name))
    if velocity_change is not None:
        builder.AddSystem(velocity_change)
        builder.Connect(velocity_change.get_output_port(), plant.GetInputPort("velocity_change"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_target_accuracy(1e-10)
    return diagram, plant, simulator


def _state(diagram, plant, simulator):
    ctx = plant.GetMyContextFromRoot(simulator.get_context())
    return plant.GetOutputPort("state").Eval(ctx)


def test_free_fall_matches_parabola():
    """With no foot in contact the CoM follows x0 + v0 t + g t²/2 exactly."""
    x0 = np.array([0.1, -0.2, 1.0, 0.5, 0.3, 2.0])
    diagram, plant, sim = _build(np.zeros(6), [0, 0], np.full(6, 500.0), x0)
    sim.AdvanceTo(0.7)
    t = 0.7
    pos = x0[:3] + x0[3:] * t + 0.5 * np.array([0, 0, -G]) * t**2
    vel = x0[3:] + np.array([0, 0, -G]) * t
    np.testing.assert_allclose(_state(diagram, plant, sim), np.r_[pos, vel], atol=1e-9)


def test_pulling_leg_gives_zero_force():
    """A desired force pointing from the CoM towards the foot (a pull) produces no force."""
    com = np.array([0.0, 0.0, 1.0])
    feet = np.array([[0.0, 0.1, 0.0], [0.0, -0.1, 0.0]])
    pull = (feet - com) * 100.0
    forces = point_foot_leg_forces(com, feet, np.ones(2), pull, 1.5)
    np.testing.assert_array_equal(forces, np.zeros((2, 3)))
    # The same force reversed pushes and is passed through unchanged (it is along the leg).
    np.testing.assert_allclose(point_foot_leg_forces(com, feet, np.ones(2), -pull, 1.5), -pull)


def test_orthogonal_desired_force_gives_zero():
    """A desired force orthogonal to the leg has no component the leg can produce."""
    rng = np.random.default_rng(3)
    com = np.array([0.2, 0.1, 0.9])
    feet = rng.normal(size=(2, 3)) * 0.2
    legs = com - feet
    ortho = np.cross(legs, rng.normal(size=(2, 3)))
    forces = point_foot_leg_forces(com, feet, np.ones(2), ortho, 1.5)
    np.testing.assert_allclose(forces, 0.0, atol=1e-12)


def test_general_force_is_projection_and_limits_apply():
    """A random desired force is projected on the leg; swing or over-long legs give zero."""
    rng = np.random.default_rng(7)
    com = np.array([0.0, 0.0, 1.0])
    feet = np.array([[0.1, 0.1, 0.0], [0.0, -0.1, 0.0]])
    f_des = np.array([[10.0, -5.0, 600.0], [3.0, 2.0, 400.0]]) + rng.normal(size=(2, 3))
    forces = point_foot_leg_forces(com, feet, np.array([1.0, 0.0]), f_des, 1.5)
    u = (com - feet[0]) / np.linalg.norm(com - feet[0])
    np.testing.assert_allclose(forces[0], (u @ f_des[0]) * u, rtol=1e-12)
    np.testing.assert_array_equal(forces[1], 0.0)
    too_long = point_foot_leg_forces(com, feet, np.ones(2), f_des, 0.9)
    np.testing.assert_array_equal(too_long, 0.0)


def test_stance_leg_supports_weight():
    """A vertical leg under the CoM asked for m g upwards holds the CoM still."""
    params = PointMassBipedParams(mass=50.0)
    x0 = np.array([0.0, 0.0, 1.0, 0, 0, 0])
    f_des = np.r_[0, 0, params.weight, 0, 0, 0]
    diagram, plant, sim = _build(np.zeros(6), [1, 0], f_des, x0, params=params)
    sim.AdvanceTo(0.5)
    np.testing.assert_allclose(_state(diagram, plant, sim), x0, atol=1e-10)
    ctx = plant.GetMyContextFromRoot(sim.get_context())
    np.testing.assert_allclose(plant.GetOutputPort("com_acceleration").Eval(ctx), 0, atol=1e-12)
    np.testing.assert_allclose(plant.GetOutputPort("leg_forces").Eval(ctx), f_des, atol=1e-9)


def test_ballistic_with_constant_external_force():
    """Ballistic flight plus a constant external force follows the analytic parabola."""
    params = PointMassBipedParams(mass=50.0)
    x0 = np.array([0.0, 0.0, 1.0, 1.0, 0.0, 1.0])
    f_ext = np.array([-50.0, 20.0, -30.0])
    diagram, plant, sim = _build(np.zeros(6), [0, 0], np.zeros(6), x0, external_force=f_ext,
                                 params=params)
    t = 1.3
    sim.AdvanceTo(t)
    acc = f_ext / params.mass + np.array([0, 0, -G])
    expected = np.r_[x0[:3] + x0[3:] * t + 0.5 * acc * t**2, x0[3:] + acc * t]
    np.testing.assert_allclose(_state(diagram, plant, sim), expected, atol=1e-9)


def _step_source(t_step, value):
    """A velocity-change source: zero before t_step, `value` from t_step on."""
    value = np.asarray(value, float).reshape(3, 1)
    traj = PiecewisePolynomial.ZeroOrderHold(
        [0.0, t_step, t_step + 100.0], np.hstack([np.zeros((3, 1)), value, value])
    )
    return TrajectorySource(traj)


def test_velocity_change_applied_exactly_once():
    """A cumulative velocity-change step of [0,1,0] at t=0.5 raises ẏ by 1 once and only once."""
    x0 = np.array([0.0, 0.0, 10.0, 0.2, -0.3, 0.0])
    source = _step_source(0.5, [0.0, 1.0, 0.0])
    diagram, plant, sim = _build(np.zeros(6), [0, 0], np.zeros(6), x0,
                                 velocity_change=source)
    sim.AdvanceTo(0.49)
    np.testing.assert_allclose(_state(diagram, plant, sim)[3:5], [0.2, -0.3], atol=1e-12)
    sim.AdvanceTo(0.52)
    np.testing.assert_allclose(_state(diagram, plant, sim)[3:5], [0.2, 0.7], atol=1e-9)
    sim.AdvanceTo(1.5)
    s = _state(diagram, plant, sim)
    np.testing.assert_allclose(s[3:5], [0.2, 0.7], atol=1e-9)
    # Position: 0.5 s at -0.3 m/s, then ~1.0 s at 0.7 m/s (jump within one check period).
    assert abs(s[1] - (-0.3 * 1.5 + 1.0 * (1.5 - 0.5))) < 1.1e-3


def test_optional_inputs_and_required_inputs():
    """external_force and velocity_change may be left open; foot_positions may not."""
    diagram, _plant, sim = _build(np.zeros(6), [0, 0], np.zeros(6), np.r_[0, 0, 1.0, 0, 0, 0])
    sim.AdvanceTo(0.01)  # no error with the optional ports open
    builder = DiagramBuilder()
    AddPointMassBiped(builder)
    diagram = builder.Build()
    with pytest.raises(RuntimeError, match="foot_positions|not connected|input port"):
        Simulator(diagram).AdvanceTo(0.01)


def test_no_direct_feedthrough_to_state():
    """The state output does not depend directly on any input, in particular the leg forces."""
    plant = PointMassBiped()
    state = plant.GetOutputPort("state").get_index()
    for name in ("leg_force_desired", "foot_positions", "contact", "external_force",
                 "velocity_change"):
        assert not plant.HasDirectFeedthrough(plant.GetInputPort(name).get_index(), state)
    assert plant.HasDirectFeedthrough(
        plant.GetInputPort("leg_force_desired").get_index(),
        plant.GetOutputPort("com_acceleration").get_index(),
    )


def test_set_initial_state_and_validation():
    """SetInitialState writes position and velocity; bad parameters raise ConfigError."""
    plant = PointMassBiped()
    ctx = plant.CreateDefaultContext()
    plant.SetInitialState(ctx, [1, 2, 3], [4, 5, 6])
    np.testing.assert_array_equal(plant.GetOutputPort("state").Eval(ctx), [1, 2, 3, 4, 5, 6])
    with pytest.raises(ConfigError, match="mass"):
        PointMassBipedParams(mass=-1.0)
    with pytest.raises(ConfigError, match="leg_length_max"):
        PointMassBipedParams(leg_length_max=0.0)
    with pytest.raises(ConfigError, match="initial_state"):
        PointMassBiped(initial_state=np.zeros(5))
