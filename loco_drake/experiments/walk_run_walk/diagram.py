"""Walk → run → walk: DCM walking, BID running and DCM walking in one diagram.

``MakeWalkRunWalkDiagram(scenario)`` (called by
:func:`~loco_drake.experiments.run.diagram.MakeRunningDiagram` for a
:class:`~loco_drake.experiments.run.scenario.RunScenario` with ``walk_run_walk.walk_steps``)
wires three reference chains and one whole-body QP::

    walk-in plan ─► gait state machine, DCM walking planner, swing-foot planner ──┐
    running gait ⇄ whole-body running planner (BID, joystick) ────────────────────┤
    run-to-walk footsteps ─► gait state machine, DCM planner, swing planner ──────┤
                                                                                  ▼
                                          gait mode switch ─► whole-body QP ─► plant
                                            │ running on/off ─► running gait

* walking in (ch. 5): the robot starts standing and walks a straight plan;
* launch: the single support of walking step ``walk_run_walk.walk_steps`` is the first BID
  stance: the running gait is switched on there and plans a stance from the measured CoM on
  the measured stance sole; the airborne walking swing foot becomes the first running swing
  foot (:class:`~loco_drake.systems.running_controller.WholeBodyRunningPlanner` holds the
  measured state while the gait is off);
* running (ch. 6): the joystick speed profile (``joystick.speed_points``) accelerates the run
  and slows it down again; the reference is re-anchored to the measured CoM at each
  touch-down;
* hand-over: at the first running touch-down after ``walk_run_walk.handover_after``
  (:class:`~loco_drake.systems.run_to_walk.RunToWalkFootsteps`) a walking plan begins with a
  single support on the landed foot, its next step taken from the measured DCM, and the
  walk ends standing.
"""

from __future__ import annotations

import numpy as np

from loco_drake.experiments.run.diagram import (
    RunDiagram,
    add_logs,
    add_perturbation,
    add_running_chain,
    running_log_ports,
    running_setup,
)
from loco_drake.experiments.run.scenario import RunScenario
from loco_drake.robots.model import nominal_positions
from loco_drake.running.gait_phase import HOLD, GaitState
from loco_drake.systems.com_state import AddCenterOfMassState
from loco_drake.systems.footstep_source import AddFootstepSource
from loco_drake.systems.gait_mode_switch import SIGNALS, AddGaitModeSwitch
from loco_drake.systems.gait_state_machine import AddGaitStateMachine
from loco_drake.systems.run_to_walk import RunToWalkFootsteps, WalkOutFootholds
from loco_drake.systems.swing_foot_planner import AddSwingFootPlanner
from loco_drake.systems.walking_planner import AddWalkingPlanner
from loco_drake.systems.whole_body_controller import AddWholeBodyController
from loco_drake.walking import footstep_generation as steps
from loco_drake.walking.swing import SwingParams
from loco_drake.walking.walking_plan import WalkingPlanParams
from loco_drake.wbc.pipeline import resolve_pipelined

#: The walking-out chain takes over this long after the hand-over touch-down [s].
HANDOVER_LAG = 3e-3


def _nominal_stance(plant, robot, instance):
    """Nominal q0, sole distance [m], CoM height over the soles [m], CoM offset [m] ahead
    of the soles' midpoint, CoM [m] and soles (2, 3) [m] of the standing robot."""
    q0 = nominal_positions(plant, robot, instance)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, instance, q0)
    soles = np.array([plant.GetFrameByName(f, instance).CalcPoseInWorld(context).translation()
                      for f in robot.sole_frames])
    com = plant.CalcCenterOfMassPositionInWorld(context, [instance])
    middle = soles.mean(axis=0)
    width = float(np.linalg.norm((soles[0] - soles[1])[:2]))
    return q0, width, float(com[2] - middle[2]), float(com[0] - middle[0]), com, soles


def walking_params(scenario: RunScenario, dz_vrp: float, stance_offset: float, robot):
    """DCM walking planner parameters of the walking phases (thesis defaults of ch. 5)."""
    return WalkingPlanParams(dz_vrp=dz_vrp, stance_offset=stance_offset,
                             limits=steps.FootstepLimits.from_robot(robot))


def _add_walking_chain(builder, prefix, source_port, plan, params, mass, com_state, period,
                       clearance, footholds_filter=None):
    """Gait state machine, DCM walking planner and swing-foot planner on ``source_port``'s
    plan; returns the four controller signals' ports and the planner."""
    gait = AddGaitStateMachine(builder, plan)
    planner = AddWalkingPlanner(builder, params, mass, plan, None, period)
    swing = AddSwingFootPlanner(builder, plan, SwingParams(clearance=clearance), period=period)
    for system in (gait, planner, swing):
        system.set_name(f"{prefix}_{system.get_name()}")
        builder.Connect(source_port, system.GetInputPort("footstep_plan"))
    builder.Connect(com_state.get_output_port(), planner.GetInputPort("com_state"))
    if footholds_filter is None:
        builder.Connect(planner.GetOutputPort("footholds"), swing.GetInputPort("footholds"))
    else:
        builder.Connect(planner.GetOutputPort("footholds"),
                        footholds_filter.GetInputPort("footholds"))
        builder.Connect(source_port, footholds_filter.GetInputPort("footstep_plan"))
        builder.Connect(footholds_filter.GetOutputPort("footholds"),
                        swing.GetInputPort("footholds"))
    ports = {"com_force_desired": planner.GetOutputPort("com_force_desired"),
             "contact_state": gait.GetOutputPort("contact_state"),
             "foot_references": swing.GetOutputPort("foot_reference_vector"),
             "torso_reference": swing.GetOutputPort("torso_reference")}
    return ports, planner, (gait, planner, swing)


def MakeWalkRunWalkDiagram(scenario: RunScenario, meshcat=None) -> RunDiagram:
    """Build the walk → run → walk diagram of ``scenario`` (``meshcat``: replay only)."""
    scenario.validate()
    robot, design, gait, builder, plant, scene_graph, instance, terrain = running_setup(scenario)
    q0, width, dz_vrp, stance_offset, com0_p, soles0 = _nominal_stance(plant, robot, instance)
    plant.SetDefaultPositions(instance, q0)
    x0 = np.concatenate([q0, np.zeros(plant.num_velocities(instance))])
    mass = plant.CalcTotalMass(plant.CreateDefaultContext(), [instance])
    com0 = np.concatenate([com0_p, np.zeros(3)])
    params = walking_params(scenario, dz_vrp, stance_offset, robot)
    period = scenario.simulation.controller_period
    walk_in, launch_side = _walk_in_plan(scenario, robot, width)

    controller = AddWholeBodyController(builder, plant, instance, robot, scenario.wbc, period,
                                        resolve_pipelined(scenario.pipelined_controller))
    com_state = AddCenterOfMassState(builder, plant, instance)
    source = AddFootstepSource(builder, walk_in)
    walk_in_ports, walk_in_planner, _ = _add_walking_chain(
        builder, "walk_in", source.GetOutputPort("footstep_plan"), walk_in, params, mass,
        com_state, period, 0.08)
    reference = scenario.make_reference(com0[:2])
    planner, running_gait = add_running_chain(
        builder, scenario, plant, instance, robot, design, gait, mass, com0, soles0,
        reference, com_state, first_side=launch_side,
        initial_gait_state=GaitState(HOLD, 0.0, 0))
    handover = _add_handover(builder, scenario, plant, instance, robot, launch_side, width,
                             float(np.sqrt(dz_vrp / params.gravity)), running_gait, com_state)
    walk_out_ports, walk_out_planner = _add_walk_out(builder, handover, params, mass,
                                                     com_state, period)

    chains = {"walk_in": walk_in_ports, "walk_out": walk_out_ports,
              "run": {name: planner.GetOutputPort(name) for name, _ in SIGNALS}}
    switch = _add_mode_switch(builder, scenario, chains, handover, running_gait, controller)
    perturbation = add_perturbation(builder, scenario, plant, robot, instance)

    visualizer = None
    if meshcat is not None:
        from loco_drake.systems.replay import AddReplayVisualizer, set_replay_camera

        visualizer = AddReplayVisualizer(builder, scene_graph, meshcat,
                                     scenario.simulation.visualization)
        speed = scenario.joystick.speed
        set_replay_camera(meshcat, (0.5 * speed * scenario.duration, 0.0, 0.8),
                          distance=4.0 + 0.2 * speed * scenario.duration)
    logs = add_logs(builder, _log_ports(plant, instance, com_state, running_gait, controller,
                                        perturbation, switch, planner))
    diagram = builder.Build()
    diagram.set_name("walk_run_walk")
    return RunDiagram(diagram, plant, scene_graph, instance, robot, controller, planner, gait,
                      design, running_gait, reference, terrain, logs, visualizer, mass, x0,
                      mode_switch=switch, handover=handover,
                      walk_chains={"walk_in": walk_in_planner, "walk_out": walk_out_planner})


def _walk_in_plan(scenario: RunScenario, robot, width: float):
    """The straight walk from standing (``walk_steps`` + 3 steps, ``width`` [m] apart) and
    the side (+1 left) of its launch step ``walk_steps``."""
    limits = steps.FootstepLimits.from_robot(robot)
    walk = scenario.walk_run_walk
    k_launch = int(walk.walk_steps)
    walk_in = steps.straight_walk(k_launch + 3, walk.step_length, width, limits=limits,
                                  step_time=walk.step_time,
                                  double_support_time=walk.double_support)
    return walk_in, 1 if walk_in.sides[k_launch] == "left" else -1


def _add_walk_out(builder, handover, params, mass: float, com_state, period: float):
    """The walking-out chain on the hand-over's footstep plan (its footholds relayed by
    :class:`WalkOutFootholds`); returns its controller signals' ports and its planner."""
    model = handover.GetOutputPort("footstep_plan").Allocate().get_value()
    relay = builder.AddSystem(WalkOutFootholds(model))
    relay.set_name("walk_out_footholds")
    ports, planner, _ = _add_walking_chain(
        builder, "walk_out", handover.GetOutputPort("footstep_plan"), model, params, mass,
        com_state, period, 0.08, relay)
    return ports, planner


def _add_handover(builder, scenario: RunScenario, plant, instance, robot, launch_side: int,
                  width: float, time_constant: float, running_gait, com_state):
    """The run-to-walk footstep source: at the first running touch-down after
    ``walk_run_walk.handover_after`` a walking plan from the measured DCM (``time_constant``
    [s] of the walking DCM, ``width`` [m] the nominal sole distance)."""
    walk = scenario.walk_run_walk
    handover = builder.AddSystem(RunToWalkFootsteps(
        plant, instance, robot, launch_side, walk.handover_after, walk.step_time,
        walk.double_support, width, time_constant, walk.max_step, walk.handover_delay,
        period=scenario.simulation.controller_period))
    handover.set_name("run_to_walk_footsteps")
    builder.Connect(running_gait.GetOutputPort("gait_state"),
                    handover.GetInputPort("running_gait_state"))
    builder.Connect(plant.get_state_output_port(instance), handover.GetInputPort("plant_state"))
    builder.Connect(com_state.get_output_port(), handover.GetInputPort("com_state"))
    return handover


def _add_mode_switch(builder, scenario: RunScenario, chains: dict, handover, running_gait,
                     controller):
    """The gait mode switch between the ``chains`` (walk in, run, walk out) into the QP;
    it switches the running gait on at the launch."""
    period = scenario.simulation.controller_period
    switch = AddGaitModeSwitch(builder, scenario.walk_run_walk.launch_time, period,
                               HANDOVER_LAG)
    for chain, ports in chains.items():
        for name, _ in SIGNALS:
            builder.Connect(ports[name], switch.GetInputPort(f"{chain}_{name}"))
    builder.Connect(handover.GetOutputPort("handover_time"), switch.GetInputPort("handover_time"))
    builder.Connect(switch.GetOutputPort("running_enabled"), running_gait.GetInputPort("enabled"))
    for name, _ in SIGNALS:
        builder.Connect(switch.GetOutputPort(name), controller.GetInputPort(name))
    return switch


def _log_ports(plant, instance, com_state, running_gait, controller, perturbation, switch,
               planner) -> dict:
    """The logged ports: the signals of :class:`~loco_drake.experiments.run.metrics.RunLog`
    with the QP's inputs taken after the mode switch, and the mode."""
    ports = running_log_ports(plant, instance, com_state, running_gait, controller,
                              perturbation)
    ports["mode"] = switch.GetOutputPort("mode")
    for name, _ in SIGNALS:
        ports[name] = switch.GetOutputPort(name)  # what the QP was given
    for name in ("aim_points", "targets", "phase", "diagnostics"):
        ports[name] = planner.GetOutputPort(name)
    return ports
