"""The whole-body running diagram (thesis ch. 6 embedded in the ch. 4 QP, §6.8.2).

``MakeRunningDiagram(scenario, meshcat=None)`` wires::

    plant ─► CoM state ─► running gait state machine (flight ⇄ stance from the CoM) ─┐
      │          │                     ▲ gait timing [z_TD, T_s]                    │
      │          └──────► whole-body running planner (BID + swing references) ◄─────┘
      │                        │ F_ext,des, contact state, sole and torso references
      └───────────────────► whole-body QP controller ─► plant actuation

around a discrete ``MultibodyPlant`` (SAP) on flat ground, with a scheduled force on the
pelvis for pushes. The run starts at an apex in the air, at rest horizontally (or with the
start speed), and a virtual joystick ramps the speed to the target; the feet aim at the
BID aim points.

Gait state machine (flight → stance): the CoM reaches the planned touch-down height while
descending (the instant the ballistic prediction (6.6) planned the swing foot to arrive;
the flight of the whole-body CoM is exactly ballistic, so the foot and the CoM meet the
plan together); stance → flight when the stance time is over.

Options: the joystick reference re-anchored to the measured CoM at each touch-down
(``joystick.reference_leash``, used by ``push``); a disturbance observer whose estimate the
stance force leaves to the perturbation (``observer.enabled``) and the BID preview may plan
with as a known force (``observer.preview``); swing references that land early and a
touch-down that waits for the landing sole (``swing.arrival_lead``,
``swing.touchdown_sole_height``). A config with ``walk_run_walk.walk_steps`` is the
walk → run → walk of :mod:`loco_drake.experiments.walk_run_walk.diagram`, built from the
parts defined here (the ``run`` experiment picks the builder).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.primitives import LogVectorOutput

from loco_drake.errors import ConfigError
from loco_drake.experiments.run.scenario import RunScenario
from loco_drake.experiments.whole_body import (
    AddObserverIfEnabled,
    AddRobotPlant,
    WholeBodyDiagram,
)
from loco_drake.robots.model import nominal_positions
from loco_drake.running.bid_params import BidPlannerParams
from loco_drake.running.joystick_targets import JoystickReference, JoystickTargets
from loco_drake.systems.com_state import AddCenterOfMassState
from loco_drake.systems.perturbations import BodyForceSchedule, ForceInterval
from loco_drake.systems.running_controller import AddWholeBodyRunningPlanner
from loco_drake.systems.running_gait import AddRunningGaitStateMachine
from loco_drake.systems.whole_body_controller import AddWholeBodyController
from loco_drake.wbc.pipeline import resolve_pipelined
from loco_drake.world.ground import AddTerrain
from loco_drake.world.terrain import Terrain

#: Period of the signal log [s].
LOG_PERIOD = 0.002


@dataclass
class RunDiagram(WholeBodyDiagram):
    """The built running diagram and handles to its parts."""

    planner: object
    gait: object
    design: object
    running_gait: object
    reference: JoystickReference
    terrain: Terrain
    logs: dict
    visualizer: object
    mass: float
    x0: np.ndarray
    mode_switch: object = None  # walk → run → walk only
    handover: object = None
    walk_chains: dict = field(default_factory=dict)


def initial_state(plant, instance, robot, apex_height: float, speed: float) -> np.ndarray:
    """Robot state ``[q; v]`` in the nominal posture with the CoM at ``apex_height`` [m]
    above the sole midpoint's ground, translating with ``speed`` [m/s] along x."""
    q = nominal_positions(plant, robot, instance)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, instance, q)
    com = plant.CalcCenterOfMassPositionInWorld(context, [instance])
    q[6] += apex_height - com[2]  # floating base [qw qx qy qz x y z]
    v = np.zeros(plant.num_velocities(instance))
    v[3] = speed  # [ω; v] of the floating base
    return np.concatenate([q, v])


def running_setup(scenario: RunScenario):
    """The parts every running diagram starts from: ``(robot config, gait design, gait at
    the scenario's speed, builder, plant, scene graph, robot instance, terrain)``, with the
    robot on flat ground in a finalized discrete plant."""
    robot = scenario.robot_config()
    design, gait = scenario.gait_design(robot)
    builder, plant, scene_graph, instance = AddRobotPlant(scenario.simulation, robot)
    terrain = Terrain.flat()
    AddTerrain(plant, robot, terrain)
    plant.Finalize()
    return robot, design, gait, builder, plant, scene_graph, instance, terrain


def MakeRunningDiagram(scenario: RunScenario, meshcat=None) -> RunDiagram:
    """Build the whole-body running diagram of ``scenario`` (recorded into ``meshcat``).

    Raises:
        ConfigError: ``scenario.walk_run_walk.walk_steps`` > 0: that is the walk → run → walk
            diagram (:func:`~loco_drake.experiments.walk_run_walk.diagram.MakeWalkRunWalkDiagram`).
    """
    scenario.validate()
    walk_steps = scenario.walk_run_walk.walk_steps
    if walk_steps:
        raise ConfigError(f"walk_run_walk.walk_steps={walk_steps!r}: build the walk → run → "
                          "walk with MakeWalkRunWalkDiagram (or the run experiment)")
    robot, design, gait, builder, plant, scene_graph, instance, terrain = running_setup(scenario)
    x0 = initial_state(plant, instance, robot, gait.apex_height,
                       scenario.joystick.start_speed)
    mass, com0, soles0 = _start(plant, instance, robot, x0)
    controller = AddWholeBodyController(builder, plant, instance, robot, scenario.wbc,
                                        scenario.simulation.controller_period,
                                        resolve_pipelined(scenario.pipelined_controller))
    com_state = AddCenterOfMassState(builder, plant, instance)
    reference = scenario.make_reference(com0[:2])
    planner, running_gait = add_running_chain(builder, scenario, plant, instance, robot, design,
                                              gait, mass, com0, soles0, reference, com_state)
    for name in ("com_force_desired", "contact_state", "foot_references", "torso_reference"):
        builder.Connect(planner.GetOutputPort(name), controller.GetInputPort(name))
    perturbation = add_perturbation(builder, scenario, plant, robot, instance)
    observer = AddObserverIfEnabled(builder, scenario, plant, instance, mass, com_state,
                                    planner.GetInputPort("perturbation_estimate"))

    visualizer = None
    if meshcat is not None:
        visualizer = _add_visualization(builder, scene_graph, meshcat, plant, instance, robot,
                                        scenario, planner, controller, com_state)
    ports = running_log_ports(plant, instance, com_state, running_gait, controller,
                              perturbation)
    for name in ("com_force_desired", "contact_state", "foot_references", "aim_points",
                 "targets", "phase", "diagnostics"):
        ports[name] = planner.GetOutputPort(name)
    if observer is not None:
        ports["perturbation_estimate"] = observer.GetOutputPort("perturbation_estimate")
    logs = add_logs(builder, ports)
    diagram = builder.Build()
    diagram.set_name("run")
    return RunDiagram(diagram, plant, scene_graph, instance, robot, controller, planner, gait,
                      design, running_gait, reference, terrain, logs, visualizer, mass, x0)


def _start(plant, instance, robot, x0: np.ndarray):
    """Set ``x0`` as the plant's default state; return the robot's mass [kg], its CoM
    state ``[c; ċ]`` (6,) [m, m/s] and its sole positions (2, 3) [m] in ``x0``."""
    nq = plant.num_positions(instance)
    plant.SetDefaultPositions(instance, x0[:nq])
    context = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(context, instance, x0)
    mass = plant.CalcTotalMass(context, [instance])
    com0 = np.concatenate([plant.CalcCenterOfMassPositionInWorld(context, [instance]),
                           plant.CalcCenterOfMassTranslationalVelocityInWorld(context,
                                                                              [instance])])
    soles0 = np.array([plant.GetFrameByName(f, instance).CalcPoseInWorld(context).translation()
                       for f in robot.sole_frames])
    return mass, com0, soles0


def stance_point_in_sole(plant, instance, robot, choice: str) -> np.ndarray:
    """``p_SP`` [m] (2, 3), left and right, in each sole frame of the BID point foot
    ``choice`` (see :attr:`~loco_drake.experiments.run.scenario.BidPlannerConfig.stance_point`):
    zero for ``"sole"``; for ``"ankle"`` the foot body's origin in the sole frame with its
    normal (z) component dropped."""
    if choice == "sole":
        return np.zeros((2, 3))
    context = plant.CreateDefaultContext()
    points = []
    for frame_name, body_name in zip(robot.sole_frames,
                                     (robot.left_foot_body, robot.right_foot_body)):
        frame = plant.GetFrameByName(frame_name, instance)
        body = plant.GetBodyByName(body_name, instance)
        if frame.body().index() not in {b.index() for b in plant.GetBodiesWeldedTo(body)}:
            raise ConfigError(f"planner.stance_point='ankle': sole frame {frame_name!r} is "
                              f"not welded to the foot body {body_name!r}")
        # the foot body's origin in the sole frame (fixed: welded)
        p_SB = plant.CalcRelativeTransform(context, frame, body.body_frame()).translation()
        points.append([p_SB[0], p_SB[1], 0.0])
    return np.array(points)


def running_log_ports(plant, instance, com_state, running_gait, controller,
                      perturbation) -> dict:
    """The logged ports every running diagram has: plant state, CoM state, gait state, the
    QP's foot wrenches, actuation, diagnostics and task residuals, and the applied
    perturbation."""
    return {
        "state": plant.get_state_output_port(instance),
        "com_state": com_state.get_output_port(),
        "gait_state": running_gait.GetOutputPort("gait_state"),
        "foot_wrenches": controller.GetOutputPort("foot_wrenches"),
        "actuation": controller.GetOutputPort("actuation"),
        "qp_diagnostics": controller.GetOutputPort("qp_diagnostics"),
        "qp_task_residuals": controller.GetOutputPort("qp_task_residuals"),
        "perturbation": perturbation.GetOutputPort("force"),
    }


def add_logs(builder, ports: dict) -> dict:
    """A ``LogVectorOutput`` of every port, named ``log_<name>``."""
    logs = {}
    for name, port in ports.items():
        logs[name] = LogVectorOutput(port, builder, LOG_PERIOD)
        logs[name].set_name(f"log_{name}")
    return logs


def add_perturbation(builder, scenario: RunScenario, plant, robot, instance):
    """The scheduled pelvis forces of ``scenario`` into the plant."""
    body = plant.GetBodyByName(robot.pelvis_body, instance)
    forces = [ForceInterval(r[0], r[1], list(r[2:5])) for r in scenario.forces]
    perturbation = builder.AddSystem(BodyForceSchedule(body, forces))
    perturbation.set_name("perturbation")
    builder.Connect(perturbation.GetOutputPort("applied_spatial_force"),
                    plant.get_applied_spatial_force_input_port())
    return perturbation


def add_running_chain(builder, scenario: RunScenario, plant, instance, robot, design, gait,
                      mass, com0, soles0, reference, com_state, first_side: int = 1,
                      initial_gait_state=None):
    """The running gait state machine and the whole-body running planner, connected to the
    CoM state, the plant and each other; returns ``(planner, running_gait)``."""
    joystick, planner_config, swing = scenario.joystick, scenario.planner, scenario.swing
    targets = JoystickTargets(reference, joystick.step_width, first_side=first_side,
                              crossover_clearance=joystick.crossover_margin())
    params = BidPlannerParams(
        mass=mass, stance_time=gait.stance_time, touchdown_height=gait.touchdown_height,
        apex_height=gait.apex_height, num_stances=planner_config.num_stances,
        terminal=planner_config.terminal, project_to_leg=planner_config.project_to_leg,
        max_touchdown_leg_length=(design.max_touchdown_leg_length
                                  if scenario.active_gait.leg_length_limit else None),
        period=scenario.simulation.controller_period,
        replan_period=planner_config.replan_period,
        preview_perturbation=scenario.observer.preview,
        preview_stance_share=scenario.observer.stance_share,
        reference_leash=joystick.leash())
    kwargs = {} if initial_gait_state is None else {"initial_state": initial_gait_state}
    if swing.touchdown_sole_height > 0:
        kwargs["contact_height"] = swing.touchdown_sole_height
    period = scenario.simulation.controller_period
    running_gait = AddRunningGaitStateMachine(builder, period, **kwargs)
    heading = lambda t: reference.heading_at(float(t))
    planner = AddWholeBodyRunningPlanner(
        builder, params, targets, plant, instance, robot, com0, soles0,
        swing.params(), heading, planner_config.project_to_leg,
        stance_point_in_sole(plant, instance, robot, planner_config.stance_point))
    builder.Connect(com_state.get_output_port(), running_gait.GetInputPort("com_state"))
    builder.Connect(com_state.get_output_port(), planner.GetInputPort("com_state"))
    builder.Connect(plant.get_state_output_port(instance), planner.GetInputPort("plant_state"))
    builder.Connect(planner.GetOutputPort("gait_timing"),
                    running_gait.GetInputPort("gait_timing"))
    builder.Connect(running_gait.GetOutputPort("gait_state"), planner.GetInputPort("gait_state"))
    if swing.touchdown_sole_height > 0:
        builder.Connect(planner.GetOutputPort("landing_sole_height"),
                        running_gait.GetInputPort("landing_sole_height"))
    return planner, running_gait


def _add_visualization(builder, scene_graph, meshcat, plant, instance, robot, scenario,
                       planner, controller, com_state):
    from loco_drake.systems.replay import AddReplayVisualizer, set_replay_camera
    from loco_drake.systems.running_markers import RunningMarkers

    visualizer = AddReplayVisualizer(builder, scene_graph, meshcat,
                                     scenario.simulation.visualization)
    speed = scenario.joystick.speed
    set_replay_camera(meshcat, (0.5 * speed * scenario.duration, 0.0, 0.8),
                      distance=4.0 + 0.3 * speed * scenario.duration)
    markers = builder.AddSystem(RunningMarkers(meshcat, plant, instance, robot))
    markers.set_name("running_markers")
    builder.Connect(plant.get_state_output_port(instance), markers.GetInputPort("plant_state"))
    builder.Connect(com_state.get_output_port(), markers.GetInputPort("com_state"))
    builder.Connect(planner.GetOutputPort("aim_points"), markers.GetInputPort("aim_points"))
    builder.Connect(controller.GetOutputPort("foot_wrenches"),
                    markers.GetInputPort("foot_wrenches"))
    return visualizer
