"""The point-mass running diagram (thesis §6.8.1).

``MakePointMassRunDiagram(scenario)`` wires the running gait state machine and the BID
planner around the point-mass biped, with a perturbation schedule; targets come from a
virtual joystick (``course="joystick"``) or from stepping stones (``course="stones"``).

The biped's CoM state feeds the gait state machine (flight ⇄ stance) and the BID planner;
the planner sends the gait timing ``[z_TD, T_s]`` to the state machine and the desired leg
force, the foot positions and the contact flags to the biped; the perturbation schedule
adds the unknown forces and the velocity pushes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from loco_drake.experiments.pointmass_run.scenario import PointMassRunScenario
from loco_drake.systems.bid_planner import AddBidPlanner
from loco_drake.systems.perturbations import PerturbationSchedule
from loco_drake.systems.pointmass_biped import AddPointMassBiped, PointMassBipedParams
from loco_drake.systems.running_gait import AddRunningGaitStateMachine
from loco_drake.world.terrain import Terrain

#: Signals logged every LOG_PERIOD [s].
LOG_PERIOD = 0.002
#: The BID planner's outputs that are logged.
PLANNER_LOGS = ("leg_force_desired", "foot_positions", "contact", "aim_points", "targets",
                "phase", "diagnostics")


@dataclass
class PointMassRunDiagram:
    """The built diagram and the systems a run needs to read.

    ``fall_times`` collects the time [s] of the fall the simulator's monitor detected (see
    :meth:`~loco_drake.experiments.pointmass_run.experiment.PointMassRunExperiment.configure_simulator`).
    """

    diagram: object
    plant: object
    gait: object
    planner: object
    perturbations: object
    targets: object
    terrain: Terrain
    logs: dict
    fall_times: list = field(default_factory=list)


def MakePointMassRunDiagram(scenario: PointMassRunScenario, meshcat=None) -> PointMassRunDiagram:
    """Build the point-mass running diagram of ``scenario``.

    ``meshcat`` is accepted for symmetry with the whole-body builders; the replay is drawn
    from the logs after the run.
    """
    terrain = scenario.make_terrain()
    targets = scenario.make_targets()
    params = scenario.controller_params()
    x0 = scenario.initial_state()
    builder = DiagramBuilder()
    plant = AddPointMassBiped(builder, PointMassBipedParams(mass=scenario.mass), x0)
    gait = AddRunningGaitStateMachine(builder, scenario.control_period)
    planner = AddBidPlanner(builder, params, targets, x0, scenario.initial_feet())
    perturbations = builder.AddSystem(PerturbationSchedule(scenario.force_intervals(),
                                                           scenario.velocity_pushes()))
    perturbations.set_name("perturbations")
    builder.Connect(plant.GetOutputPort("state"), gait.GetInputPort("com_state"))
    builder.Connect(plant.GetOutputPort("state"), planner.GetInputPort("com_state"))
    builder.Connect(planner.GetOutputPort("gait_timing"), gait.GetInputPort("gait_timing"))
    builder.Connect(gait.GetOutputPort("gait_state"), planner.GetInputPort("gait_state"))
    for name in ("leg_force_desired", "foot_positions", "contact"):
        builder.Connect(planner.GetOutputPort(name), plant.GetInputPort(name))
    for name in ("external_force", "velocity_change"):
        builder.Connect(perturbations.GetOutputPort(name), plant.GetInputPort(name))
    logs = {name: LogVectorOutput(planner.GetOutputPort(name), builder, LOG_PERIOD)
            for name in PLANNER_LOGS}
    logs["state"] = LogVectorOutput(plant.GetOutputPort("state"), builder, LOG_PERIOD)
    logs["leg_forces"] = LogVectorOutput(plant.GetOutputPort("leg_forces"), builder, LOG_PERIOD)
    logs["external_force"] = LogVectorOutput(
        perturbations.GetOutputPort("external_force"), builder, LOG_PERIOD
    )
    for name, sink in logs.items():
        sink.set_name(f"log_{name}")
    diagram = builder.Build()
    diagram.set_name("pointmass_run")
    return PointMassRunDiagram(diagram, plant, gait, planner, perturbations, targets, terrain,
                               logs)
