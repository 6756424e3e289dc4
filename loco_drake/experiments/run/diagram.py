"""Whole-body BID running of the humanoid (thesis ch. 6 embedded in the ch. 4 QP, §6.8.2).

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
(``reference_leash``, used by ``push``); a disturbance observer whose estimate the stance
force leaves to the perturbation (``observer``) and the BID preview may plan with as a known
force (``observer_preview``); swing references that land early and a
touch-down that waits for the landing sole (``swing_arrival_lead``,
``touchdown_sole_height``). With ``walk_steps`` the diagram is the walk → run → walk of
:mod:`loco_drake.scenarios.walk_run_walk`.

No ``from __future__ import annotations``: ``yaml_load_typed`` reads the field types.
"""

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
from loco_drake.running.bid_controller import BidPlannerParams
from loco_drake.running.wb_gait import GaitScaling, running_gait_for_speed, scaled_gait_design
from loco_drake.running.wb_swing import RunningSwingParams
from loco_drake.world.ground import AddTerrain
from loco_drake.scenarios.running_targets import JoystickReference, JoystickTargets
from loco_drake.world.terrain import Terrain
from loco_drake.systems.com_state import AddCenterOfMassState
from loco_drake.systems.perturbations import BodyForceSchedule, ForceInterval
from loco_drake.systems.running_controller import AddWholeBodyRunningPlanner
from loco_drake.systems.running_gait import AddRunningGaitStateMachine
from loco_drake.systems.whole_body_controller import AddWholeBodyController
from loco_drake.tools.validation import check_choice, check_fraction, check_positive
from loco_drake.wbc.config import WbcConfig

#: Torque limit used for every joint when ``torque_limits="off"`` [N m].
UNLIMITED_TORQUE = 1.0e4
#: Period of the signal log [s].
LOG_PERIOD = 0.002


def _running_wbc() -> WbcConfig:
    return WbcConfig()


@dataclass
class RunScenario:
    """A whole-body running run.

    Attributes:
        name: scenario name (metrics, output folder).
        robot: bundled robot name or robot YAML path.
        speed: target forward speed of the joystick [m/s].
        start_speed: speed at t = 0 [m/s] (the CoM starts with it).
        ramp_start, ramp_time: the speed ramps linearly from ``start_speed`` to ``speed``
            from ``ramp_start`` over ``ramp_time`` [s].
        speed_points: if given, the joystick speed profile instead of the ramp: rows
            ``[t s, v m/s]``, piecewise linear (``start_speed`` still sets the initial CoM
            speed).
        yaw_rate_points: joystick yaw rate, rows ``[t_start s, ω rad/s]``.
        step_width: lateral distance of left and right targets [m].
        crossover_clearance: leg cross-over avoidance margin (Fig. 6.7) [m]; < 0: off.
        flight_fraction: f_flight of the gait design (6.49), (6.52) [-].
        touchdown_leg_ratio: l_leg,TD,max over the straight-leg CoM–sole distance [-].
        apex_above_touchdown: Δz_TD,apex,nominal [m].
        design_speed: speed the gait design is made for [m/s]; 0: ``speed``.
        leg_length_limit: the active touch-down height reduction (6.53).
        terminal: BID preview terminal, ``"velocity"``, ``"periodic"`` or ``"stop"``.
        num_stances: previewed stances N.
        project_to_leg: command the point-foot projection (6.46) of the force.
        swing_clearance: sole height at mid-swing [m].
        swing_arrival_lead: the swing reference lands this long before the predicted
            touch-down [s] (the sole lags its reference).
        touchdown_sole_height: > 0: the touch-down also waits until the landing sole is
            this close to the floor [m] (or the CoM is 5 cm below z_TD); 0: the CoM alone
            decides (the thesis' rule).
        torque_limits: ``"model"`` (the robot's) or ``"off"`` (every joint
            :data:`UNLIMITED_TORQUE`, as in the thesis' TORO runs).
        reference_leash: ``[along, across]`` [m]: at each touch-down the joystick reference
            is re-anchored so that the measured CoM stays this close to where the nominal
            gait puts it (``[0, 0]``: integrated from the measured CoM every stance); empty:
            the time-anchored reference of §6.8.2.
        forces: rows ``[t_start s, t_end s, F_x N, F_y N, F_z N]`` on the pelvis.
        observer: estimate the unknown force on the CoM (5.68)–(5.76) from the measured
            contact force and leave it to the perturbation in stance (see
            :class:`~loco_drake.systems.running_controller.WholeBodyRunningPlanner`).
        observer_preview: the BID preview also plans with the observer's estimate as a
            known constant force (``preview_perturbation`` of the planner: flights, focusing
            and foot targeting in the perturbed dynamics); False: only the stance force
            leaves it to the perturbation. Off by default: in the whole-body runs of ``push``
            at 2 m/s the previewed push makes the gait lean into it further than the legs
            reach and the robot falls after the first push (see :data:`SCENARIOS`).
        observer_stance_share: share in [0, 1] of the estimate the previewed stance
            profiles lean into (the rest is left to the soles' centre of pressure; the
            previewed flights use all of it).
        observer_gain: k_F of the observer [1/s].
        duration: simulated time [s].
        time_step: plant step [s] (discrete SAP).
        contact_approximation: Drake's discrete contact approximation.
        controller_period: QP, planner and gait-state-machine period [s].
        fall_height: pelvis height under which the robot has fallen [m].
        wbc: whole-body QP parameters.
        walk_steps: > 0: walk → run → walk (:mod:`loco_drake.scenarios.walk_run_walk`): the
            robot starts standing and walks with DCM walking (ch. 5); the single support of
            walking step ``walk_steps`` is the first BID stance (the launch); the run
            follows the joystick; at the first running touch-down after ``handover_after``
            [s] (plus ``handover_delay``) DCM walking takes over and stops the robot.
        walk_step_length, walk_step_time, walk_double_support: walking steps [m, s, s].
        handover_after, handover_delay: the hand-over back to walking [s].
        walk_max_step: longest step of the walk after the run [m].
    """

    name: str = "flat"
    robot: str = "loco_humanoid"
    speed: float = 2.0
    start_speed: float = 0.0
    ramp_start: float = 0.5
    ramp_time: float = 3.0
    speed_points: list[list[float]] = field(default_factory=list)
    yaw_rate_points: list[list[float]] = field(default_factory=list)
    step_width: float = 0.16
    crossover_clearance: float = -1.0
    flight_fraction: float = 0.5
    touchdown_leg_ratio: float = 0.97
    apex_above_touchdown: float = 0.06
    design_speed: float = 0.0
    leg_length_limit: bool = True
    terminal: str = "velocity"
    num_stances: int = 3
    project_to_leg: bool = False
    swing_clearance: float = 0.12
    swing_arrival_lead: float = 0.0
    touchdown_sole_height: float = 0.0
    torque_limits: str = "off"  # as in the thesis' running simulations (§6.8.2)
    reference_leash: list[float] = field(default_factory=list)
    forces: list[list[float]] = field(default_factory=list)
    observer: bool = False
    observer_preview: bool = False
    observer_stance_share: float = 1.0
    observer_gain: float = 10.0
    duration: float = 10.0
    time_step: float = 1e-3
    contact_approximation: str = "lagged"
    controller_period: float = 1e-3
    fall_height: float = 0.5
    wbc: WbcConfig = field(default_factory=_running_wbc)
    walk_steps: int = 0
    walk_step_length: float = 0.3
    walk_step_time: float = 0.8
    walk_double_support: float = 0.2
    handover_after: float = 0.0
    handover_delay: float = 0.0
    walk_max_step: float = 0.4

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        for name in ("speed", "start_speed", "ramp_start", "ramp_time", "design_speed",
                     "step_width", "swing_arrival_lead", "touchdown_sole_height"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value)) or value < 0:
                raise ConfigError(f"{name}={value!r} must be a finite number >= 0")
        for name in ("duration", "time_step", "controller_period", "fall_height",
                     "swing_clearance", "observer_gain"):
            check_positive(name, getattr(self, name))
        check_choice("torque_limits", self.torque_limits, ("model", "off"))
        check_fraction("observer_stance_share", self.observer_stance_share)
        check_choice("terminal", self.terminal, ("velocity", "periodic", "stop"))
        for i, row in enumerate(self.forces):
            if len(row) != 5 or not all(math.isfinite(v) for v in row) or row[1] <= row[0]:
                raise ConfigError(f"forces[{i}]={row!r} must be [t_start, t_end > t_start, "
                                  "F_x, F_y, F_z]")
        if self.reference_leash and (
                len(self.reference_leash) != 2
                or not all(math.isfinite(v) and v >= 0 for v in self.reference_leash)):
            raise ConfigError(f"reference_leash={self.reference_leash!r} must be empty or "
                              "[along >= 0, across >= 0] [m]")
        for i, row in enumerate(self.speed_points):
            if len(row) != 2 or not all(math.isfinite(v) for v in row) or row[1] < 0:
                raise ConfigError(f"speed_points[{i}]={row!r} must be [t, v >= 0]")
        for i, row in enumerate(self.yaw_rate_points):
            if len(row) != 2 or not all(math.isfinite(v) for v in row):
                raise ConfigError(f"yaw_rate_points[{i}]={row!r} must be [t_start, ω]")
        if int(self.walk_steps) != self.walk_steps or self.walk_steps < 0 or \
                self.walk_steps == 1:
            raise ConfigError(f"walk_steps={self.walk_steps!r} must be 0 (no walking) or an "
                              "integer >= 2 (the launch step of the walk)")
        if self.walk_steps:
            for name in ("walk_step_length", "walk_step_time", "walk_double_support",
                         "walk_max_step"):
                check_positive(name, getattr(self, name))
            for name in ("handover_after", "handover_delay"):
                value = getattr(self, name)
                if not (math.isfinite(value) and value >= 0):
                    raise ConfigError(f"{name}={value!r} must be a finite number >= 0")
            if self.walk_double_support >= self.walk_step_time:
                raise ConfigError(f"walk_double_support={self.walk_double_support!r} must be "
                                  f"< walk_step_time={self.walk_step_time!r}")
            if self.handover_after <= self.launch_time:
                raise ConfigError(f"handover_after={self.handover_after!r} must be after the "
                                  f"launch at {self.launch_time:.3f} s")
        _ = self.scaling  # validates the gait scaling fields
        self.wbc.validate()

    @property
    def scaling(self) -> GaitScaling:
        """The TORO → model gait scaling."""
        return GaitScaling(self.flight_fraction, self.touchdown_leg_ratio,
                           self.apex_above_touchdown)

    @property
    def launch_time(self) -> float:
        """Start of the first BID stance of a walk → run → walk [s]: the single support of
        walking step ``walk_steps`` (0 without walking)."""
        if not self.walk_steps:
            return 0.0
        return self.walk_steps * self.walk_step_time + self.walk_double_support

    @property
    def gait_speed(self) -> float:
        """Speed the gait design is made for [m/s]."""
        return self.design_speed if self.design_speed > 0 else self.speed

    def make_reference(self, start_position) -> JoystickReference:
        """The joystick's nominal CoM path."""
        points = [(0.0, self.start_speed), (self.ramp_start, self.start_speed),
                  (self.ramp_start + self.ramp_time, self.speed)]
        if self.speed_points:
            points = [tuple(r) for r in self.speed_points]
        return JoystickReference(start_position=start_position, speed_points=points,
                                 yaw_rate_points=[tuple(r) for r in self.yaw_rate_points],
                                 horizon=self.duration + 5.0)


SCENARIOS = {
    "flat": ({}, "speed ramp from rest to 2 m/s on flat ground, then steady"),
    "fast": ({"speed": 3.0, "flight_fraction": 0.6},
             ("speed ramp from rest to 3 m/s with f_flight = 0.6, then steady: the fastest "
              "run found that holds 10 s with the torque limits off (3.25 m/s falls)")),
    "hop": ({"speed": 0.0, "duration": 4.0}, "running in place (hopping from foot to foot)"),
    "push": ({"speed": 2.0, "flight_fraction": 0.6, "duration": 10.0, "ramp_time": 2.0,
              "reference_leash": [0.0, 0.0], "observer": True,
              "forces": [[3.0, 4.5, -150.0, 0.0, 0.0], [5.5, 6.5, 0.0, 80.0, 0.0]]},
             ("Fig. 6.15 protocol at 2 m/s (f_flight 0.6; the thesis pushes TORO at 3/5 of its "
              "top speed, this is 2/3 of the model's 3 m/s): -150 N backwards 3-4.5 s, 80 N "
              "sideways 5.5-6.5 s; the joystick reference is re-anchored to the measured CoM at "
              "every touch-down and the observer's estimate is offset in the stance force "
              "(6 of 6 runs with the pushes shifted by 0-0.25 s recover)")),
    "walk-run-walk": ({"speed": 2.0, "duration": 10.5, "walk_steps": 3,
                       "reference_leash": [0.0, 0.0],
                       "speed_points": [[0.0, 0.375], [2.6, 0.375], [4.1, 2.0], [5.6, 2.0],
                                        [7.6, 0.0]],
                       "handover_after": 8.2},
                      ("DCM walking (0.3 m steps of 0.8 s) from standing; the single support "
                       "of step 3 launches the first BID stance (2.6 s); the run accelerates to "
                       "2 m/s, holds it and slows to running in place; at the first touch-down "
                       "after 8.2 s DCM walking takes over from the measured DCM and stops")),
    "turn": ({"speed": 1.5, "duration": 10.0, "ramp_time": 2.0, "crossover_clearance": 0.05,
                  "yaw_rate_points": [[3.0, 0.5], [6.0, 0.0]]},
             "curving run, 0.5 rad/s for 3 s, leg cross-over avoidance"),
}


def make_scenario(name: str, **overrides) -> RunScenario:
    """A named scenario (see :data:`SCENARIOS`) with fields overridden.

    Raises:
        ConfigError: unknown name or invalid field.
        InfeasibleError: a speed the gait design cannot make feasible.
    """
    check_choice("scenario", name, SCENARIOS.keys())
    fields = dict(SCENARIOS[name][0], name=name)
    fields.update(overrides)
    scenario = RunScenario(**fields)
    straight = _straight_leg_length(load_robot_config(scenario.robot))
    running_gait_for_speed(scaled_gait_design(straight, scenario.scaling), scenario.gait_speed)
    return scenario


@dataclass
class RunDiagram:
    """The built running diagram and handles to its parts."""

    diagram: object
    plant: object
    scene_graph: object
    robot_instance: object
    robot_config: object
    controller: object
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


def _straight_leg_length(robot) -> float:
    """CoM–sole distance [m] of ``robot`` standing with straight legs."""
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    instance = AddHumanoid(plant, robot)
    plant.Finalize()
    straight = dataclasses.replace(robot, nominal_posture={})
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, nominal_positions(plant, straight, instance))
    com = plant.CalcCenterOfMassPositionInWorld(context, [instance])
    sole = plant.GetFrameByName(robot.left_sole_frame, instance).CalcPoseInWorld(context)
    return float(com[2] - sole.translation()[2])


def _robot(scenario: RunScenario):
    robot = load_robot_config(scenario.robot)
    if scenario.torque_limits == "off":
        robot = dataclasses.replace(
            robot, torque_limits={k: UNLIMITED_TORQUE for k in robot.torque_limits})
    return robot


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
    robot = _robot(scenario)
    design = scaled_gait_design(_straight_leg_length(robot), scenario.scaling)
    gait = running_gait_for_speed(design, scenario.gait_speed)
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=scenario.time_step,
        discrete_contact_approximation=scenario.contact_approximation), builder)
    instance = AddHumanoid(plant, robot)
    terrain = Terrain.flat()
    AddTerrain(plant, robot, terrain)
    plant.Finalize()
    return robot, design, gait, builder, plant, scene_graph, instance, terrain


def MakeRunningDiagram(scenario: RunScenario, meshcat=None) -> RunDiagram:
    """Build the whole-body running diagram of ``scenario`` (recorded into ``meshcat``);
    with ``walk_steps`` the walk → run → walk diagram
    (:func:`~loco_drake.scenarios.walk_run_walk.MakeWalkRunWalkDiagram`)."""
    scenario.validate()
    if scenario.walk_steps:
        from loco_drake.scenarios.walk_run_walk import MakeWalkRunWalkDiagram

        return MakeWalkRunWalkDiagram(scenario, meshcat)
    robot, design, gait, builder, plant, scene_graph, instance, terrain = running_setup(scenario)
    x0 = initial_state(plant, instance, robot, gait.apex_height, scenario.start_speed)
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
    controller = AddWholeBodyController(builder, plant, instance, robot, scenario.wbc,
                                        scenario.controller_period)
    com_state = AddCenterOfMassState(builder, plant, instance)
    reference = scenario.make_reference(com0[:2])
    planner, running_gait = add_running_chain(builder, scenario, plant, instance, robot, design,
                                              gait, mass, com0, soles0, reference, com_state)
    for name in ("com_force_desired", "contact_state", "foot_references", "torso_reference"):
        builder.Connect(planner.GetOutputPort(name), controller.GetInputPort(name))
    perturbation = add_perturbation(builder, scenario, plant, robot, instance)
    observer = add_observer(builder, scenario, plant, instance, mass, com_state, planner)

    visualizer = None
    if meshcat is not None:
        visualizer = _add_visualization(builder, scene_graph, meshcat, plant, instance, robot,
                                        scenario, planner, controller, com_state)
    ports = {
        "state": plant.get_state_output_port(instance),
        "com_state": com_state.get_output_port(),
        "gait_state": running_gait.GetOutputPort("gait_state"),
        "foot_wrenches": controller.GetOutputPort("foot_wrenches"),
        "actuation": controller.GetOutputPort("actuation"),
        "qp_diagnostics": controller.GetOutputPort("qp_diagnostics"),
        "perturbation": perturbation.GetOutputPort("force"),
    }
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


def add_logs(builder, ports: dict) -> dict:
    """A ``LogVectorOutput`` of every port, named ``log_<name>``."""
    logs = {}
    for name, port in ports.items():
        logs[name] = LogVectorOutput(port, builder, LOG_PERIOD)
        logs[name].set_name(f"log_{name}")
    return logs


def add_observer(builder, scenario: RunScenario, plant, instance, mass: float, com_state,
                 planner):
    """With ``scenario.observer``: the disturbance observer (5.68)–(5.76) on the measured
    contact force, feeding the running planner's ``perturbation_estimate``."""
    if not scenario.observer:
        return None
    from loco_drake.systems.disturbance_observer import AddMeasuredForceObserver

    return AddMeasuredForceObserver(builder, plant, instance, mass, scenario.observer_gain,
                                    scenario.controller_period, com_state.get_output_port(),
                                    planner.GetInputPort("perturbation_estimate"))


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
    targets = JoystickTargets(
        reference, scenario.step_width, first_side=first_side,
        crossover_clearance=(scenario.crossover_clearance
                             if scenario.crossover_clearance >= 0 else None))
    params = BidPlannerParams(
        mass=mass, stance_time=gait.stance_time, touchdown_height=gait.touchdown_height,
        apex_height=gait.apex_height, num_stances=scenario.num_stances,
        terminal=scenario.terminal, project_to_leg=scenario.project_to_leg,
        max_touchdown_leg_length=(design.max_touchdown_leg_length
                                  if scenario.leg_length_limit else None),
        period=scenario.controller_period,
        preview_perturbation=scenario.observer_preview,
        preview_stance_share=scenario.observer_stance_share,
        reference_leash=(tuple(scenario.reference_leash) if scenario.reference_leash
                         else None))
    kwargs = {} if initial_gait_state is None else {"initial_state": initial_gait_state}
    if scenario.touchdown_sole_height > 0:
        kwargs["contact_height"] = scenario.touchdown_sole_height
    running_gait = AddRunningGaitStateMachine(builder, scenario.controller_period, **kwargs)
    heading = lambda t: float(reference.pose_row(float(t))[4])
    planner = AddWholeBodyRunningPlanner(
        builder, params, targets, plant, instance, robot, com0, soles0,
        RunningSwingParams(clearance=scenario.swing_clearance,
                           arrival_lead=scenario.swing_arrival_lead), heading,
        scenario.project_to_leg)
    builder.Connect(com_state.get_output_port(), running_gait.GetInputPort("com_state"))
    builder.Connect(com_state.get_output_port(), planner.GetInputPort("com_state"))
    builder.Connect(plant.get_state_output_port(instance), planner.GetInputPort("plant_state"))
    builder.Connect(planner.GetOutputPort("gait_timing"),
                    running_gait.GetInputPort("gait_timing"))
    builder.Connect(running_gait.GetOutputPort("gait_state"), planner.GetInputPort("gait_state"))
    if scenario.touchdown_sole_height > 0:
        builder.Connect(planner.GetOutputPort("landing_sole_height"),
                        running_gait.GetInputPort("landing_sole_height"))
    return planner, running_gait


def _add_visualization(builder, scene_graph, meshcat, plant, instance, robot, scenario,
                       planner, controller, com_state):
    from loco_drake.scenarios.replay import AddReplayVisualizer, set_replay_camera
    from loco_drake.systems.running_markers import RunningMarkers

    visualizer = AddReplayVisualizer(builder, scene_graph, meshcat)
    set_replay_camera(meshcat, (0.5 * scenario.speed * scenario.duration, 0.0, 0.8),
                      distance=4.0 + 0.3 * scenario.speed * scenario.duration)
    markers = builder.AddSystem(RunningMarkers(meshcat, plant, instance, robot))
    markers.set_name("running_markers")
    builder.Connect(plant.get_state_output_port(instance), markers.GetInputPort("plant_state"))
    builder.Connect(com_state.get_output_port(), markers.GetInputPort("com_state"))
    builder.Connect(planner.GetOutputPort("aim_points"), markers.GetInputPort("aim_points"))
    builder.Connect(controller.GetOutputPort("foot_wrenches"),
                    markers.GetInputPort("foot_wrenches"))
    return visualizer


def run_diagram():
    """The running Diagram of the default scenario (for ``loco-drake diagram run``)."""
    return MakeRunningDiagram(make_scenario("flat")).diagram
