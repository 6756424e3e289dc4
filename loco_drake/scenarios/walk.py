"""Whole-body DCM walking of the humanoid (thesis ch. 5 embedded in the ch. 4 QP).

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
and contact forces.  Scenarios are typed dataclasses (YAML-loadable with
``yaml_load_typed``); :mod:`loco_drake.scenarios.walk_run` simulates them.

No ``from __future__ import annotations``: ``yaml_load_typed`` reads the field types.
"""

import copy
import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from loco_drake.errors import ConfigError
from loco_drake.robots.config import load_robot_config
from loco_drake.robots.model import AddHumanoid, nominal_positions
from loco_drake.scenarios.ground import AddTerrain
from loco_drake.scenarios.output import load_scenario_yaml
from loco_drake.scenarios.terrain import Terrain
from loco_drake.systems.com_state import AddCenterOfMassState
from loco_drake.systems.command_source import TimeFunctionSource
from loco_drake.systems.disturbance_observer import AddMeasuredForceObserver
from loco_drake.systems.footstep_source import AddFootstepSource
from loco_drake.systems.gait_state_machine import AddGaitStateMachine
from loco_drake.systems.perturbations import (
    PUSH_DIRECTIONS,
    BodyForceSchedule,
    ForceInterval,
)
from loco_drake.systems.swing_foot_planner import AddSwingFootPlanner
from loco_drake.systems.velocity_footstep_source import AddVelocityFootstepSource
from loco_drake.systems.walking_planner import AddWalkingPlanner
from loco_drake.systems.whole_body_controller import AddWholeBodyController
from loco_drake.tools.validation import check_choice, check_nonnegative, check_positive
from loco_drake.walking import footstep_generation as steps
from loco_drake.walking.footsteps import FootstepPlan
from loco_drake.walking.swing import SwingParams
from loco_drake.walking.walking_plan import WalkingPlanParams
from loco_drake.wbc.config import WbcConfig

FOOTSTEP_KINDS = ("straight", "curved", "turn_in_place", "stairs", "velocity")


@dataclass
class WalkScenario:
    """A whole-body walking run.

    Attributes:
        name: scenario name (metrics, output folder).
        robot: bundled robot name or robot YAML path.
        footsteps: ``"straight"``, ``"curved"``, ``"turn_in_place"``, ``"stairs"`` or
            ``"velocity"`` (footsteps generated online from a velocity command).
        num_steps: footholds of the plan, the initial and final stance included.
        step_length: [m] distance between consecutive footholds along the path.
        turn_radius: [m] path radius of ``"curved"`` (> 0 turns left).
        yaw_per_step: [rad] heading change per pair of steps of ``"turn_in_place"``.
        stair_heights: [m] height changes of ``"stairs"`` (Fig. 5.12).
        tread_length: [m] tread length of ``"stairs"``.
        velocity_segments: rows ``[t_start s, v_x m/s, v_y m/s, ω_z rad/s]`` of the
            piecewise-constant command of ``"velocity"``.
        step_time: [s] duration of a step (double plus single support).
        double_support_time: [s] weight transfer at the start of each step.
        k_xi: [1/s] DCM tracking gain (5.61).
        preview_steps: steps previewed by the DCM planner (≥ 3).
        step_adjustment: adjust the next foothold (5.64–5.67).
        heel_offset, toe_offset: [m] eCMP heel/toe points from the sole centre along the foot.
        swing_clearance: [m] mid-swing height of the swing sole above the higher foothold.
        com_height_offset: [m] CoM (VRP) height relative to the nominal stance's; < 0 walks
            with more bent knees (stairs, long steps: the legs keep their reach in double
            support).  The robot starts in the nominal stance and sinks during the first
            (standing) step.
        observer: estimate the external force and lean against it (5.68–5.86).
        observer_gain: [1/s] k_F of the observer.
        lean_force: [N] lateral force on the pelvis, growing from 0 at ``lean_start`` over
            ``lean_ramp`` [s] and then held (Fig. 5.16); 0 for none.
        push_force: [N] torso push of ``push_duration`` [s] at ``push_time`` [s]; 0 for none.
        push_direction: ``"x"``, ``"y"``, ``"-x"`` or ``"-y"``.
        time_step: [s] plant step (discrete SAP).
        contact_approximation: Drake's discrete contact approximation.
        controller_period: [s] whole-body QP period.
        pipelined_controller: compute the QP in a second process, overlapping the plant
            step (one period more actuation latency; see ``WholeBodyController``).
        planner_period: [s] DCM planner and swing planner period.
        duration: [s] simulated time; 0: until 1.5 s after the last step begins.
        fall_height: [m] pelvis height above the ground under which the robot has fallen.
        wbc: whole-body QP parameters.
    """

    name: str = "flat"
    robot: str = "loco_humanoid"
    footsteps: str = "straight"
    num_steps: int = 14
    step_length: float = 0.25
    turn_radius: float = 1.5
    yaw_per_step: float = 0.35
    stair_heights: list[float] = field(
        default_factory=lambda: list(steps.FIG_5_12_HEIGHT_CHANGES))
    tread_length: float = 0.32
    velocity_segments: list[list[float]] = field(default_factory=list)
    step_time: float = 0.8
    double_support_time: float = 0.2
    k_xi: float = 3.0
    preview_steps: int = 3
    step_adjustment: bool = True
    heel_offset: float = -0.03
    toe_offset: float = 0.05
    swing_clearance: float = 0.08
    com_height_offset: float = 0.0
    observer: bool = True
    observer_gain: float = 10.0
    lean_force: float = 0.0
    lean_start: float = 1.0
    lean_ramp: float = 10.0
    push_force: float = 0.0
    push_direction: str = "y"
    push_time: float = 3.0
    push_duration: float = 0.1
    time_step: float = 1e-3
    contact_approximation: str = "lagged"
    controller_period: float = 1e-3
    pipelined_controller: bool = False
    planner_period: float = 1e-3
    duration: float = 0.0
    fall_height: float = 0.5
    wbc: WbcConfig = field(default_factory=WbcConfig)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_choice("footsteps", self.footsteps, FOOTSTEP_KINDS)
        check_choice("push_direction", self.push_direction, PUSH_DIRECTIONS)
        if int(self.num_steps) != self.num_steps or self.num_steps < 4:
            raise ConfigError(f"num_steps={self.num_steps!r} must be an integer >= 4")
        for name in ("step_length", "step_time", "double_support_time", "k_xi",
                     "observer_gain", "lean_ramp", "push_duration", "time_step",
                     "controller_period", "planner_period", "fall_height", "tread_length",
                     "swing_clearance"):
            check_positive(name, getattr(self, name))
        for name in ("lean_force", "push_force", "lean_start", "push_time", "duration"):
            check_nonnegative(name, getattr(self, name))
        for name in ("turn_radius", "yaw_per_step", "heel_offset", "toe_offset",
                     "com_height_offset"):
            if not math.isfinite(getattr(self, name)):
                raise ConfigError(f"{name}={getattr(self, name)!r} must be finite")
        for i, row in enumerate(self.velocity_segments):
            if len(row) != 4 or not all(math.isfinite(v) for v in row):
                raise ConfigError(f"velocity_segments[{i}]={row!r} must be 4 finite numbers")
        if self.footsteps == "velocity" and not self.velocity_segments:
            raise ConfigError("footsteps='velocity' needs velocity_segments")
        self.wbc.validate()

    def planner_params(self, dz_vrp: float, robot, stance_offset: float = 0.0
                       ) -> WalkingPlanParams:
        """Parameters of the DCM walking planner for the nominal CoM height ``dz_vrp`` [m]
        (plus ``com_height_offset``) and the nominal CoM ``stance_offset`` [m] ahead of the
        feet's midpoint."""
        return WalkingPlanParams(
            dz_vrp=dz_vrp + self.com_height_offset, heel_offset=self.heel_offset,
            toe_offset=self.toe_offset, stance_offset=stance_offset,
            preview_steps=self.preview_steps, k_xi=self.k_xi,
            step_adjustment=self.step_adjustment,
            limits=steps.FootstepLimits.from_robot(robot))


def load_walk_scenario(path) -> WalkScenario:
    """Load a :class:`WalkScenario` from YAML (unknown keys are errors)."""
    return load_scenario_yaml(WalkScenario, path)


SCENARIOS = {
    "flat": (dict(), "14 footholds straight ahead on flat ground"),
    "turn": (dict(footsteps="curved", num_steps=14, step_length=0.2, turn_radius=1.2),
             "a curved path of radius 1.2 m"),
    "turn-in-place": (dict(footsteps="turn_in_place", num_steps=12),
                      "turning on the spot, 0.35 rad per pair of steps"),
    "stairs": (dict(footsteps="stairs", step_time=1.2, double_support_time=0.3,
                    swing_clearance=0.10, com_height_offset=-0.05,
                    wbc=WbcConfig(foot_angular_scale=0.1, posture_weight=0.1)),
               "the height changes of Fig. 5.12: +12 +12 +12 −12 −12 −12 +10 +5 +3 −18 cm"),
    "lean": (dict(num_steps=22, lean_force=150.0, lean_start=1.0, lean_ramp=10.0,
                  observer_gain=20.0),
             "sideways force growing 0 → 150 N over 10 s while walking (Fig. 5.16)"),
    "push": (dict(num_steps=12, push_force=150.0, push_direction="y", push_time=3.3),
             "a 0.1 s torso push while walking (see --push-force, --push-direction)"),
    "long-steps": (dict(num_steps=10, step_length=0.6, com_height_offset=-0.10,
                        wbc=WbcConfig(foot_angular_scale=0.1, posture_weight=0.1)),
                   ("0.6 m steps with the CoM 10 cm lower (0.70 m steps walk too; Atlas "
                    "reached 0.70 m with this planner)")),
    "velocity": (dict(footsteps="velocity", num_steps=16,
                      velocity_segments=[[0.0, 0.25, 0.0, 0.0], [4.0, 0.3, 0.0, 0.25],
                                         [8.0, 0.15, 0.05, 0.0]]),
                 "a velocity command changing speed and heading over time"),
}


def make_scenario(name: str, **overrides) -> WalkScenario:
    """A named scenario (see :data:`SCENARIOS`) with fields overridden."""
    check_choice("scenario", name, SCENARIOS.keys())
    fields = copy.deepcopy(dict(SCENARIOS[name][0], name=name))  # no shared WbcConfig
    fields.update(overrides)
    return WalkScenario(**fields)


@dataclass
class WalkDiagram:
    """The built walking diagram and handles to its parts."""

    diagram: object
    plant: object
    scene_graph: object
    robot_instance: object
    robot_config: object
    controller: object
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

    def final_plan(self, root_context) -> FootstepPlan:
        """The footstep plan published at ``root_context``'s time (velocity commands
        extend and change it while walking)."""
        source = self.footstep_source
        return source.GetOutputPort("footstep_plan").Eval(
            source.GetMyContextFromRoot(root_context))


def make_footstep_plan(scenario: WalkScenario, step_width: float, limits):
    """The scenario's footstep plan and terrain (for ``"velocity"``: the initial plan)."""
    timing = dict(step_time=scenario.step_time, double_support_time=scenario.double_support_time)
    kind, n = scenario.footsteps, scenario.num_steps
    if kind == "stairs":
        return steps.stairs_walk(scenario.stair_heights, scenario.tread_length, step_width,
                                 limits=limits, **timing)
    if kind == "curved":
        plan = steps.curved_walk(n, scenario.step_length, scenario.turn_radius, step_width,
                                 limits=limits, **timing)
    elif kind == "turn_in_place":
        plan = steps.turn_in_place(n, scenario.yaw_per_step, step_width, limits=limits,
                                   **timing)
    elif kind == "velocity":
        command = steps.piecewise_constant_command(scenario.velocity_segments)
        plan = steps.velocity_walk(command, n, step_width, limits=limits, **timing)
    else:
        plan = steps.straight_walk(n, scenario.step_length, step_width, limits=limits,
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
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=scenario.time_step,
        discrete_contact_approximation=scenario.contact_approximation), builder)
    instance = AddHumanoid(plant, robot)
    limits = steps.FootstepLimits.from_robot(robot)
    scratch = _ScratchPlant(robot)
    q0, step_width, dz_nominal, stance_offset = _nominal_stance(scratch.plant, robot,
                                                                scratch.instance)
    params = scenario.planner_params(dz_nominal, robot, stance_offset)
    dz_vrp = params.dz_vrp
    plan, terrain = make_footstep_plan(scenario, step_width, limits)
    AddTerrain(plant, robot, terrain)
    plant.Finalize()
    plant.SetDefaultPositions(instance, q0)
    mass = plant.CalcTotalMass(plant.CreateDefaultContext(), [instance])

    controller = AddWholeBodyController(builder, plant, instance, robot, scenario.wbc,
                                        scenario.controller_period,
                                        scenario.pipelined_controller)
    com_state = AddCenterOfMassState(builder, plant, instance)
    source = _add_footstep_source(builder, scenario, plan, step_width, limits, terrain)
    gait = AddGaitStateMachine(builder, plan)
    planner = AddWalkingPlanner(builder, params, mass, plan, terrain.height,
                                scenario.planner_period)
    swing = AddSwingFootPlanner(builder, plan, SwingParams(clearance=scenario.swing_clearance),
                                period=scenario.planner_period)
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
    observer = _add_observer(builder, scenario, mass, plant, instance, com_state, planner)
    perturbation = _add_perturbation(builder, scenario, plant, robot, instance)

    visualizer = None
    if meshcat is not None:
        visualizer = _add_visualization(builder, scene_graph, meshcat, plant, instance, robot,
                                        plan, dz_vrp, com_state, planner, controller)
    logs = _add_logs(builder, scenario, plant, instance, com_state, planner, controller,
                     gait, observer, perturbation)
    diagram = builder.Build()
    diagram.set_name("walk")
    return WalkDiagram(diagram, plant, scene_graph, instance, robot, controller, planner,
                       observer, plan, terrain, logs, visualizer, q0, dz_vrp, perturbation,
                       source)


class _ScratchPlant:
    """A continuous plant of the robot alone, for nominal-stance kinematics."""

    def __init__(self, robot):
        from pydrake.multibody.plant import MultibodyPlant

        self.plant = MultibodyPlant(0.0)
        self.instance = AddHumanoid(self.plant, robot)
        self.plant.Finalize()


def _add_footstep_source(builder, scenario, plan, step_width, limits, terrain):
    if scenario.footsteps != "velocity":
        return AddFootstepSource(builder, plan)
    command = steps.piecewise_constant_command(scenario.velocity_segments)
    source = AddVelocityFootstepSource(
        builder, num_steps=scenario.num_steps, step_width=step_width,
        step_time=scenario.step_time, double_support_time=scenario.double_support_time,
        limits=limits, height_fn=terrain.height, period=scenario.planner_period)
    command_source = builder.AddSystem(TimeFunctionSource(
        lambda t: np.asarray(command(t), dtype=float), 3, "velocity_command"))
    command_source.set_name("velocity_command")
    builder.Connect(command_source.get_output_port(), source.GetInputPort("velocity_command"))
    return source


def _add_observer(builder, scenario, mass, plant, instance, com_state, planner):
    """Observer on the measured contact force (known) and the CoM velocity (5.68–5.76)."""
    if not scenario.observer:
        return None
    return AddMeasuredForceObserver(builder, plant, instance, mass, scenario.observer_gain,
                                    scenario.controller_period, com_state.get_output_port(),
                                    planner.GetInputPort("perturbation_estimate"))


def _add_perturbation(builder, scenario, plant, robot, instance):
    """Lean force on the pelvis and torso push, as one scheduled spatial force."""
    forces = []
    if scenario.lean_force > 0:
        forces.append(ForceInterval(scenario.lean_start, scenario.lean_start + scenario.lean_ramp,
                                    [0.0, scenario.lean_force, 0.0], ramp=True))
    if scenario.push_force > 0:
        direction = np.asarray(PUSH_DIRECTIONS[scenario.push_direction])
        forces.append(ForceInterval(scenario.push_time,
                                    scenario.push_time + scenario.push_duration,
                                    list(scenario.push_force * direction)))
    body = plant.GetBodyByName(robot.pelvis_body, instance)
    schedule = builder.AddSystem(BodyForceSchedule(body, forces))
    schedule.set_name("perturbation")
    builder.Connect(schedule.GetOutputPort("applied_spatial_force"),
                    plant.get_applied_spatial_force_input_port())
    return schedule


def _add_visualization(builder, scene_graph, meshcat, plant, instance, robot, plan, dz_vrp,
                       com_state, planner, controller):
    from loco_drake.scenarios.replay import AddReplayVisualizer, set_replay_camera
    from loco_drake.systems.walking_markers import WalkingMarkers

    visualizer = AddReplayVisualizer(builder, scene_graph, meshcat)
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


#: Period of the signal log [s].
LOG_PERIOD = 0.005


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
        "perturbation": perturbation.GetOutputPort("force"),
    }
    if observer is not None:
        ports["perturbation_estimate"] = observer.GetOutputPort("perturbation_estimate")
    logs = {}
    for name, port in ports.items():
        logs[name] = LogVectorOutput(port, builder, LOG_PERIOD)
        logs[name].set_name(f"log_{name}")
    return logs


def walk_diagram():
    """The walking Diagram of the default scenario (for ``loco-drake diagram walk``)."""
    return MakeWalkingDiagram(make_scenario("flat")).diagram


def with_overrides(scenario: WalkScenario, **overrides) -> WalkScenario:
    """A copy of ``scenario`` with fields replaced (validated)."""
    return dataclasses.replace(scenario, **overrides)
