"""The disturbance-observer system in a diagram with the point-mass plant."""

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from loco_drake.systems.disturbance_observer import AddDisturbanceObserver
from loco_drake.systems.pointmass_biped import AddPointMassBiped, PointMassBipedParams
from loco_drake.walking.observer import DisturbanceObserverParams


def test_estimates_an_unknown_force_on_a_flying_point_mass():
    """No contact, gravity known, unknown 50 N lateral force: the estimate reaches
    1 − e⁻¹ of it at t = 1/k_F (±2 %) and the full force after 8/k_F (±0.5 %)."""
    k_f, mass, force = 10.0, 60.0, np.array([0.0, 50.0, 0.0])
    builder = DiagramBuilder()
    plant = AddPointMassBiped(builder, PointMassBipedParams(mass=mass),
                              np.array([0, 0, 100.0, 0.3, 0, 0]))
    zeros6 = builder.AddSystem(ConstantVectorSource(np.zeros(6)))
    builder.Connect(zeros6.get_output_port(), plant.GetInputPort("foot_positions"))
    builder.Connect(zeros6.get_output_port(), plant.GetInputPort("leg_force_desired"))
    no_contact = builder.AddSystem(ConstantVectorSource(np.zeros(2)))
    builder.Connect(no_contact.get_output_port(), plant.GetInputPort("contact"))
    push = builder.AddSystem(ConstantVectorSource(force))
    builder.Connect(push.get_output_port(), plant.GetInputPort("external_force"))
    observer = AddDisturbanceObserver(
        builder, DisturbanceObserverParams(mass=mass, k_F=k_f, dt=1e-3))
    builder.Connect(plant.GetOutputPort("state"), observer.GetInputPort("com_state"))
    known = builder.AddSystem(ConstantVectorSource(np.zeros(3)))
    builder.Connect(known.get_output_port(), observer.GetInputPort("known_force"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    simulator.AdvanceTo(1.0 / k_f)
    estimate = observer.GetOutputPort("perturbation_estimate").Eval(
        observer.GetMyContextFromRoot(context))
    np.testing.assert_allclose(estimate[1], (1 - np.exp(-1)) * force[1], rtol=0.02)
    simulator.AdvanceTo(8.0 / k_f)
    estimate = observer.GetOutputPort("perturbation_estimate").Eval(
        observer.GetMyContextFromRoot(context))
    np.testing.assert_allclose(estimate, force, atol=0.005 * 50)
