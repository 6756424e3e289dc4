"""The whole-body DCM walking diagram (thesis ch. 5 embedded in the ch. 4 QP).

``MakeWalkingDiagram(scenario, meshcat=None)`` wires::

    footstep source ─► gait state machine ─────────────────────► whole-body controller ─► plant
          │                                                            ▲   ▲   ▲
          ├──────────► DCM walking planner (step adjustment, leaning) ─┘   │   │
          │                 ▲            │ adjusted footholds              │   │
          │       CoM state ┘            ▼                                 │   │
          └──────────────────────► swing-foot planner ─ feet, torso ───────┘   │
                                                                                │
    disturbance observer ◄── measured contact force, CoM state ─► planner (leaning)

around a discrete ``MultibodyPlant`` (SAP) with ``SceneGraph``; with a ``Meshcat`` the run
is recorded for a standalone HTML replay, with markers for CoM, DCM, VRP/eCMP, footholds
and contact forces.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.primitives import LogVectorOutput

from loco_drake.errors import ConfigError
from loco_drake.experiments.model_errors import AddErroneousGround, AddMeasuredState
from loco_drake.experiments.walk.scenario import FootstepsConfig, WalkScenario, robot_defaults
from loco_drake.experiments.whole_body import (
    AddObserverIfEnabled,
    AddRobotPlant,
    WholeBodyDiagram,
)
from loco_drake.robots.config import load_robot_config
from loco_drake.robots.model import AddHumanoid, nominal_positions
from loco_drake.systems.com_state import AddCenterOfMassState
from loco_drake.systems.command_source import TimeFunctionSource
from loco_drake.systems.footstep_source import AddFootstepSource
from loco_drake.systems.gait_state_machine import AddGaitStateMachine
from loco_drake.systems.perturbations import BodyForceSchedule, ForceInterval
from loco_drake.systems.swing_foot_planner import AddSwingFootPlanner
from loco_drake.systems.velocity_footstep_source import AddVelocityFootstepSource
from loco_drake.systems.walking_planner import AddWalkingPlanner
from loco_drake.systems.whole_body_controller import AddWholeBodyController
from loco_drake.walking import footstep_generation as steps
from loco_drake.walking.footsteps import FootstepPlan
from loco_drake.wbc.pipeline import resolve_pipelined
from loco_drake.world.ground import AddTerrain
from loco_drake.world.terrain import Terrain

#: Period of the signal log [s].
LOG_PERIOD = 0.005


@dataclass
class WalkDiagram(WholeBodyDiagram):
    """The built walking diagram and handles to its parts."""

    planner: object
    observer: object
    plan: FootstepPlan
    terrain: Terrain
    logs: dict
    visualizer: object
    q0: np.ndarray
    dz_vrp: float
    perturbation: object
    footstep_source: object
    measured_state: object

    def final_plan(self, root_context) -> FootstepPlan:
        """The footstep plan published at ``root_context``'s time (velocity commands
        extend and change it while walking)."""
        source = self.footstep_source
        return source.GetOutputPort("footstep_plan").Eval(
            source.GetMyContextFromRoot(root_context))


def make_footstep_plan(footsteps: FootstepsConfig, step_width: float, limits):
    """The footstep plan and terrain of ``footsteps`` (for ``"velocity"``: the initial
    plan)."""
    timing = footsteps.timing
    kind, n = footsteps.kind, footsteps.num_steps
    if kind == "stairs":
        return steps.stairs_walk(footsteps.stair_heights, footsteps.tread_length, step_width,
                                 limits=limits, **timing)
    if kind == "curved":
        plan = steps.curved_walk(n, footsteps.step_length, footsteps.turn_radius, step_width,
                                 limits=limits, **timing)
    elif kind == "turn_in_place":
        plan = steps.turn_in_place(n, footsteps.yaw_per_step, step_width, limits=limits,
                                   **timing)
    elif kind == "velocity":
        command = steps.piecewise_constant_command(footsteps.velocity_segments)
        plan = steps.velocity_walk(command, n, step_width, limits=limits, **timing)
    else:
        plan = steps.straight_walk(n, footsteps.step_length, step_width, limits=limits,
                                   **timing)
    return plan, Terrain.flat()


def _nominal_stance(plant, robot, instance):
    """Nominal q0, sole distance [m], CoM height over the soles [m] and CoM offset [m]
    ahead of the soles' midpoint."""
    q0 = nominal_positions(plant, robot, instance)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, instance, q0)
    soles = [plant.GetFrameByName(f, instance).CalcPoseInWorld(context).translation()
             for f in (robot.left_sole_frame, robot.right_sole_frame)]
    com = plant.CalcCenterOfMassPositionInWorld(context, [instance])
    width = float(np.linalg.norm((soles[0] - soles[1])[:2]))
    middle = 0.5 * (soles[0] + soles[1])
    return q0, width, float(com[2] - middle[2]), float(com[0] - middle[0])


def MakeWalkingDiagram(scenario: WalkScenario, meshcat=None) -> WalkDiagram:
    """Build the whole-body walking diagram of ``scenario`` (recorded into ``meshcat``)."""
    scenario.validate()
    robot = load_robot_config(scenario.robot)
    scenario = robot_defaults(scenario, robot)
    builder, plant, scene_graph, instance = AddRobotPlant(scenario.simulation, robot)
    limits = steps.FootstepLimits.from_robot(robot)
    scratch = _ScratchPlant(robot)
    q0, step_width, dz_nominal, stance_offset = _nominal_stance(scratch.plant, robot,
                                                                scratch.instance)
    params = scenario.dcm.planner_params(dz_nominal, robot, stance_offset)
    dz_vrp = params.dz_vrp
    plan, terrain = make_footstep_plan(scenario.footsteps, step_width, limits)
    _add_ground(plant, robot, terrain, scenario.errors)
    plant.Finalize()
    plant.SetDefaultPositions(instance, q0)
    mass = plant.CalcTotalMass(plant.CreateDefaultContext(), [instance])

    period = scenario.simulation.controller_period
    measured = AddMeasuredState(builder, plant, instance, scenario.errors, period)
    controller = AddWholeBodyController(builder, plant, instance, robot, scenario.wbc,
                                        period, resolve_pipelined(scenario.pipelined_controller),
                                        measured.port)
    com_state = AddCenterOfMassState(builder, plant, instance, measured.port)
    source = _add_footstep_source(builder, scenario, plan, step_width, limits, terrain)
    gait, planner = _add_walking_chain(builder, scenario, params, mass, plan, terrain,
                                       source, com_state, controller)
    observer = AddObserverIfEnabled(builder, scenario, plant, instance, mass, com_state,
                                    planner.GetInputPort("perturbation_estimate"))
    perturbation = _add_perturbation(builder, scenario, plant, robot, instance)

    visualizer = None
    if meshcat is not None:
        visualizer = _add_visualization(builder, scene_graph, meshcat,
                                        scenario.simulation.visualization, plant, instance, robot,
                                        plan, dz_vrp, com_state, planner, controller)
    logs = _add_logs(builder, scenario, plant, instance, com_state, planner, controller,
                     gait, observer, perturbation)
    diagram = builder.Build()
    diagram.set_name("walk")
    return WalkDiagram(diagram, plant, scene_graph, instance, robot, controller, planner,
                       observer, plan, terrain, logs, visualizer, q0, dz_vrp, perturbation,
                       source, measured)


def _add_walking_chain(builder, scenario, params, mass, plan, terrain, source, com_state,
                       controller):
    """Gait state machine, DCM walking planner and swing-foot planner on ``source``'s plan,
    feeding the controller's contact state, CoM force, foot and torso references."""
    gait = AddGaitStateMachine(builder, plan)
    planner = AddWalkingPlanner(builder, params, mass, plan, terrain.height,
                                scenario.dcm.planner_period)
    swing = AddSwingFootPlanner(builder, plan, scenario.swing.params(),
                                period=scenario.dcm.planner_period)
    for system in (gait, planner, swing):
        builder.Connect(source.GetOutputPort("footstep_plan"),
                        system.GetInputPort("footstep_plan"))
    builder.Connect(com_state.get_output_port(), planner.GetInputPort("com_state"))
    builder.Connect(planner.GetOutputPort("footholds"), swing.GetInputPort("footholds"))
    builder.Connect(gait.GetOutputPort("contact_state"), controller.GetInputPort("contact_state"))
    builder.Connect(planner.GetOutputPort("com_force_desired"),
                    controller.GetInputPort("com_force_desired"))
    builder.Connect(swing.GetOutputPort("foot_reference_vector"),
                    controller.GetInputPort("foot_references"))
    builder.Connect(swing.GetOutputPort("torso_reference"),
                    controller.GetInputPort("torso_reference"))
    return gait, planner


def _add_ground(plant, robot, terrain, errors):
    """The terrain of the plan, or the erroneous floor of ``errors`` (flat plans only)."""
    if not errors.changes_floor:
        AddTerrain(plant, robot, terrain)
        return
    if terrain.kind != "flat":
        raise ConfigError("errors.floor_height, floor_tilt and friction apply to flat ground "
                          f"only, not to the {terrain.kind!r} terrain of this plan")
    AddErroneousGround(plant, robot, errors)


class _ScratchPlant:
    """A continuous plant of the robot alone, for nominal-stance kinematics."""

    def __init__(self, robot):
        from pydrake.multibody.plant import MultibodyPlant

        self.plant = MultibodyPlant(0.0)
        self.instance = AddHumanoid(self.plant, robot)
        self.plant.Finalize()


def _add_footstep_source(builder, scenario, plan, step_width, limits, terrain):
    footsteps = scenario.footsteps
    if footsteps.kind != "velocity":
        return AddFootstepSource(builder, plan)
    command = steps.piecewise_constant_command(footsteps.velocity_segments)
    source = AddVelocityFootstepSource(
        builder, num_steps=footsteps.num_steps, step_width=step_width,
        step_time=footsteps.step_time, double_support_time=footsteps.double_support_time,
        limits=limits, height_fn=terrain.height, period=scenario.dcm.planner_period)
    command_source = builder.AddSystem(TimeFunctionSource(
        lambda t: np.asarray(command(t), dtype=float), 3, "velocity_command"))
    command_source.set_name("velocity_command")
    builder.Connect(command_source.get_output_port(), source.GetInputPort("velocity_command"))
    return source


def _add_perturbation(builder, scenario, plant, robot, instance):
    """Lean force on the pelvis and torso push, as one scheduled spatial force."""
    forces = []
    lean = scenario.lean
    if lean.force > 0:
        forces.append(ForceInterval(lean.start, lean.end, [0.0, lean.force, 0.0], ramp=True))
    push = scenario.push
    if push.force > 0:
        forces.append(ForceInterval(push.start, push.end, list(push.vector)))
    body = plant.GetBodyByName(robot.pelvis_body, instance)
    schedule = builder.AddSystem(BodyForceSchedule(body, forces, (0.0, 0.0, push.height)))
    schedule.set_name("perturbation")
    builder.Connect(schedule.GetOutputPort("applied_spatial_force"),
                    plant.get_applied_spatial_force_input_port())
    return schedule


def _add_visualization(builder, scene_graph, meshcat, visualization, plant, instance, robot,
                       plan, dz_vrp, com_state, planner, controller):
    from loco_drake.systems.replay import AddReplayVisualizer, set_replay_camera
    from loco_drake.systems.walking_markers import WalkingMarkers

    visualizer = AddReplayVisualizer(builder, scene_graph, meshcat, visualization)
    centre = np.mean(plan.footholds, axis=0)
    set_replay_camera(meshcat, centre + [0.0, 0.0, 0.5], distance=3.0)
    markers = builder.AddSystem(WalkingMarkers(meshcat, plant, instance, robot,
                                               plan.footholds, dz_vrp, yaws=plan.yaws))
    markers.set_name("walking_markers")
    builder.Connect(plant.get_state_output_port(instance), markers.GetInputPort("plant_state"))
    builder.Connect(com_state.get_output_port(), markers.GetInputPort("com_state"))
    for name in ("dcm", "vrp_reference", "footholds"):
        builder.Connect(planner.GetOutputPort(name), markers.GetInputPort(name))
    builder.Connect(controller.GetOutputPort("foot_wrenches"),
                    markers.GetInputPort("foot_wrenches"))
    return visualizer


def _add_logs(builder, scenario, plant, instance, com_state, planner, controller, gait,
              observer, perturbation):
    ports = {
        "state": plant.get_state_output_port(instance),
        "com_state": com_state.get_output_port(),
        "dcm": planner.GetOutputPort("dcm"),
        "dcm_reference": planner.GetOutputPort("dcm_reference"),
        "vrp_reference": planner.GetOutputPort("vrp_reference"),
        "ecmp_reference": planner.GetOutputPort("ecmp_reference"),
        "com_force_desired": planner.GetOutputPort("com_force_desired"),
        "step_index": planner.GetOutputPort("step_index"),
        "contact_state": gait.GetOutputPort("contact_state"),
        "foot_wrenches": controller.GetOutputPort("foot_wrenches"),
        "actuation": controller.GetOutputPort("actuation"),
        "qp_diagnostics": controller.GetOutputPort("qp_diagnostics"),
        "qp_task_residuals": controller.GetOutputPort("qp_task_residuals"),
        "perturbation": perturbation.GetOutputPort("force"),
    }
    if observer is not None:
        ports["perturbation_estimate"] = observer.GetOutputPort("perturbation_estimate")
    logs = {}
    for name, port in ports.items():
        logs[name] = LogVectorOutput(port, builder, LOG_PERIOD)
        logs[name].set_name(f"log_{name}")
    return logs
