"""Point-mass DCM walking scenarios (thesis §5.4.1, Figs. 5.9–5.11).

``MakePointMassWalkDiagram(scenario)`` wires footstep source → DCM planner (tracking, step
adjustment, leaning) → point-mass biped, with a perturbation schedule and the disturbance
observer; ``run_scenario(scenario)`` simulates it and returns the metrics.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain

from loco_drake.errors import ConfigError
from loco_drake.world.terrain import Terrain
from loco_drake.systems.disturbance_observer import AddDisturbanceObserver
from loco_drake.systems.footstep_source import AddFootstepSource
from loco_drake.systems.perturbations import ForceInterval, PerturbationSchedule, VelocityPush
from loco_drake.systems.pointfoot_dcm_planner import AddPointFootDcmPlanner
from loco_drake.systems.pointmass_biped import AddPointMassBiped, PointMassBipedParams
from loco_drake.tools.validation import check_choice, check_positive
from loco_drake.walking.footsteps import FootstepPlan, straight_footholds
from loco_drake.walking.observer import DisturbanceObserverParams
from loco_drake.walking.pointfoot_walking import PointFootWalkingParams

#: Signals logged every LOG_PERIOD [s].
LOG_PERIOD = 0.005


@dataclass
class PointMassWalkScenario:
    """A point-mass walking run: terrain, footsteps, controller and perturbations.

    Attributes:
        name: scenario name (for outputs).
        terrain: ``"flat"`` or ``"crater"`` (the crater of Fig. 5.9, −0.10 m to +0.50 m).
        num_steps: number of footholds, initial stance included.
        step_length: distance along the path between consecutive footholds [m].
        step_width: lateral distance between left and right footholds [m].
        step_time: duration of each step [s].
        mass: point mass [kg].
        dz_vrp: VRP height over the eCMP [m].
        k_xi: DCM tracking gain [1/s].
        preview_steps: steps previewed beyond the current one.
        step_adjustment: adjust the next foothold (§5.4.1).
        observer: estimate the perturbation force and lean against it (5.68–5.86).
        observer_gain: observer gain k_F [1/s] (time constant 1/k_F).
        observer_force_limit: clamp of the estimate's norm [N].
        control_period: planner/controller period [s].
        forces: unknown perturbation forces.
        pushes: sudden CoM velocity changes.
        duration: simulated time [s]; 0 means until the plan ends plus one step.
    """

    name: str = "flat"
    terrain: str = "flat"
    num_steps: int = 16
    step_length: float = 0.3
    step_width: float = 0.2
    step_time: float = 0.5
    mass: float = 60.0
    dz_vrp: float = 0.8
    k_xi: float = 4.0
    preview_steps: int = 4
    step_adjustment: bool = True
    observer: bool = True
    observer_gain: float = 20.0
    observer_force_limit: float = 500.0
    control_period: float = 0.001
    forces: list[ForceInterval] = field(default_factory=list)
    pushes: list[VelocityPush] = field(default_factory=list)
    duration: float = 0.0

    def __post_init__(self):
        check_choice("terrain", self.terrain, {"flat", "crater"})
        if int(self.num_steps) != self.num_steps or self.num_steps < 3:
            raise ConfigError(f"num_steps={self.num_steps!r} must be an integer >= 3")
        for name in ("step_length", "step_width", "step_time", "mass", "observer_gain",
                     "observer_force_limit", "control_period"):
            check_positive(name, getattr(self, name))
        if self.duration < 0 or not np.isfinite(self.duration):
            raise ConfigError(f"duration={self.duration!r} must be >= 0")
        self.controller_params()  # validates dz_vrp, k_xi, preview_steps

    def controller_params(self) -> PointFootWalkingParams:
        """The walking controller's parameters."""
        return PointFootWalkingParams(
            mass=self.mass, dz_vrp=self.dz_vrp, k_xi=self.k_xi,
            preview_steps=self.preview_steps, step_adjustment=self.step_adjustment,
        )

    def make_terrain(self) -> Terrain:
        """The ground of this scenario."""
        return Terrain.crater() if self.terrain == "crater" else Terrain.flat()

    def make_plan(self, terrain: Terrain) -> FootstepPlan:
        """Footholds preplanned on the known 3D ground (black points of Fig. 5.9)."""
        footholds, sides = straight_footholds(
            self.num_steps, self.step_length, self.step_width, terrain.height
        )
        return FootstepPlan(footholds, sides, self.step_time)

    @property
    def end_time(self) -> float:
        """Simulated time [s]."""
        if self.duration > 0:
            return self.duration
        return (self.num_steps + 1) * self.step_time


def _crater() -> PointMassWalkScenario:
    """§5.4.1: crater, 10 % lateral force 2.25–6.75 s, 1 m/s pushes at 2.75 s and 3.75 s."""
    return PointMassWalkScenario(
        name="crater", terrain="crater", num_steps=22,
        forces=[ForceInterval(2.25, 6.75, [0.0, 58.86, 0.0])],
        pushes=[VelocityPush(2.75, [0.0, 1.0, 0.0]), VelocityPush(3.75, [0.0, 0.0, -1.0])],
    )


SCENARIOS = {
    "flat": (lambda: PointMassWalkScenario(name="flat"),
             "16 steps on flat ground, no perturbation"),
    "push": (lambda: PointMassWalkScenario(
        name="push", num_steps=16,
        pushes=[VelocityPush(2.75, [0.0, 1.0, 0.0]), VelocityPush(3.75, [0.0, 0.0, -1.0])]),
             "flat ground, lateral and vertical 1 m/s pushes"),
    "crater": (_crater, "§5.4.1: crater terrain, 10 % lateral force, two 1 m/s pushes"),
}


def make_scenario(name: str, **overrides) -> PointMassWalkScenario:
    """A named scenario, with fields overridden (e.g. ``observer=False``)."""
    check_choice("scenario", name, SCENARIOS.keys())
    scenario = SCENARIOS[name][0]()
    return dataclasses.replace(scenario, **overrides) if overrides else scenario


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
    terrain = scenario.make_terrain()
    plan = scenario.make_plan(terrain)
    params = scenario.controller_params()
    builder = DiagramBuilder()
    source = AddFootstepSource(builder, plan)
    planner = AddPointFootDcmPlanner(builder, params, terrain.height, plan,
                                     scenario.control_period)
    x0 = _initial_state(params, plan)
    plant = AddPointMassBiped(builder, PointMassBipedParams(mass=scenario.mass), x0)
    perturbations = builder.AddSystem(PerturbationSchedule(scenario.forces, scenario.pushes))
    perturbations.set_name("perturbations")
    builder.Connect(source.get_output_port(), planner.GetInputPort("footstep_plan"))
    builder.Connect(plant.GetOutputPort("state"), planner.GetInputPort("com_state"))
    for name in ("leg_force_desired", "foot_positions", "contact"):
        builder.Connect(planner.GetOutputPort(name), plant.GetInputPort(name))
    for name in ("external_force", "velocity_change"):
        builder.Connect(perturbations.GetOutputPort(name), plant.GetInputPort(name))
    observer = None
    if scenario.observer:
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
    diagram = builder.Build()
    diagram.set_name("pointmass_walk")
    return PointMassWalkDiagram(diagram, plant, planner, observer, perturbations, plan,
                                terrain, logs)


def _initial_state(params: PointFootWalkingParams, plan: FootstepPlan) -> np.ndarray:
    """CoM at rest on the initial DCM reference, so the walk starts without error."""
    from loco_drake.walking.pointfoot_walking import PointFootWalkingController

    controller = PointFootWalkingController(params, lambda x, y: np.zeros_like(x))
    xi_ref = controller.reference(plan, plan.start_time, np.array(plan.footholds))[5]
    return np.concatenate([xi_ref, np.zeros(3)])
