"""The point-mass DCM walking diagram (thesis §5.4.1, Figs. 5.9–5.11).

``MakePointMassWalkDiagram(scenario)`` wires footstep source → DCM planner (tracking, step
adjustment, leaning) → point-mass biped, with a perturbation schedule and the disturbance
observer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain

from loco_drake.experiments.pointmass_walk.scenario import PointMassWalkScenario
from loco_drake.systems.disturbance_observer import AddDisturbanceObserver
from loco_drake.systems.footstep_source import AddFootstepSource
from loco_drake.systems.perturbations import PerturbationSchedule
from loco_drake.systems.pointfoot_dcm_planner import AddPointFootDcmPlanner
from loco_drake.systems.pointmass_biped import AddPointMassBiped, PointMassBipedParams
from loco_drake.walking.footsteps import FootstepPlan
from loco_drake.walking.observer import DisturbanceObserverParams
from loco_drake.walking.pointfoot_walking import PointFootWalkingParams
from loco_drake.world.terrain import Terrain

#: Signals logged every LOG_PERIOD [s].
LOG_PERIOD = 0.005


@dataclass
class PointMassWalkDiagram:
    """The built diagram and the systems a run needs to read."""

    diagram: object
    plant: object
    planner: object
    observer: object
    perturbations: object
    plan: FootstepPlan
    terrain: Terrain
    logs: dict


def MakePointMassWalkDiagram(scenario: PointMassWalkScenario, meshcat=None):
    """Build the point-mass walking diagram of ``scenario``.

    ``meshcat`` is accepted for symmetry with the whole-body builders; the point-mass replay
    is drawn from the logs after the run.
    """
    scenario.validate()
    terrain = scenario.make_terrain()
    plan = scenario.make_plan(terrain)
    params = scenario.controller_params()
    builder = DiagramBuilder()
    source = AddFootstepSource(builder, plan)
    planner = AddPointFootDcmPlanner(builder, params, terrain.height, plan,
                                     scenario.control_period)
    x0 = _initial_state(params, plan)
    plant = AddPointMassBiped(builder, PointMassBipedParams(mass=scenario.mass), x0)
    perturbations = builder.AddSystem(PerturbationSchedule(
        [f.interval() for f in scenario.forces], [p.push() for p in scenario.pushes]))
    perturbations.set_name("perturbations")
    builder.Connect(source.get_output_port(), planner.GetInputPort("footstep_plan"))
    builder.Connect(plant.GetOutputPort("state"), planner.GetInputPort("com_state"))
    for name in ("leg_force_desired", "foot_positions", "contact"):
        builder.Connect(planner.GetOutputPort(name), plant.GetInputPort(name))
    for name in ("external_force", "velocity_change"):
        builder.Connect(perturbations.GetOutputPort(name), plant.GetInputPort(name))
    observer = _add_observer(builder, scenario, plant, planner)
    logs = _add_logs(builder, plant, planner, perturbations, observer)
    diagram = builder.Build()
    diagram.set_name("pointmass_walk")
    return PointMassWalkDiagram(diagram, plant, planner, observer, perturbations, plan,
                                terrain, logs)


def _add_observer(builder, scenario, plant, planner):
    """The disturbance observer (5.68–5.76) on the summed leg forces (known) and the CoM
    state, feeding the planner's leaning (5.77–5.86); None without ``scenario.observer``."""
    if not scenario.observer:
        return None
    observer = AddDisturbanceObserver(builder, DisturbanceObserverParams(
        mass=scenario.mass, k_F=scenario.observer_gain, dt=scenario.control_period,
        force_limit=scenario.observer_force_limit))
    leg_sum = builder.AddSystem(MatrixGain(np.hstack([np.eye(3), np.eye(3)])))
    leg_sum.set_name("leg_force_sum")
    builder.Connect(plant.GetOutputPort("leg_forces"), leg_sum.get_input_port())
    builder.Connect(leg_sum.get_output_port(), observer.GetInputPort("known_force"))
    builder.Connect(plant.GetOutputPort("state"), observer.GetInputPort("com_state"))
    builder.Connect(observer.GetOutputPort("perturbation_estimate"),
                    planner.GetInputPort("perturbation_estimate"))
    return observer


def _add_logs(builder, plant, planner, perturbations, observer) -> dict:
    """Signal logs every :data:`LOG_PERIOD`, named ``log_<signal>``."""
    logs = {name: LogVectorOutput(planner.GetOutputPort(name), builder, LOG_PERIOD)
            for name in ("dcm", "dcm_reference", "vrp_reference", "ecmp_desired",
                         "ecmp_feasible", "foot_positions", "contact", "step_index")}
    logs["state"] = LogVectorOutput(plant.GetOutputPort("state"), builder, LOG_PERIOD)
    logs["external_force"] = LogVectorOutput(
        perturbations.GetOutputPort("external_force"), builder, LOG_PERIOD)
    if observer is not None:
        logs["perturbation_estimate"] = LogVectorOutput(
            observer.GetOutputPort("perturbation_estimate"), builder, LOG_PERIOD)
    for name, sink in logs.items():
        sink.set_name(f"log_{name}")
    return logs


def _initial_state(params: PointFootWalkingParams, plan: FootstepPlan) -> np.ndarray:
    """CoM at rest on the initial DCM reference, so the walk starts without error."""
    from loco_drake.walking.pointfoot_walking import PointFootWalkingController

    controller = PointFootWalkingController(params, lambda x, y: np.zeros_like(x))
    xi_ref = controller.reference(plan, plan.start_time, np.array(plan.footholds))[5]
    return np.concatenate([xi_ref, np.zeros(3)])
