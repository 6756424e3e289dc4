"""The whole-body running experiment's config (thesis §6.8.2).

:class:`RunScenario` composes the joystick (:class:`JoystickConfig`), the gait design
(6.49)-(6.53) scaled to the robot (:class:`ScaledGaitDesignConfig`), the BID planner
(:class:`BidPlannerConfig`), the swing feet (:class:`RunningSwingConfig`), the disturbance
observer (:class:`RunningObserverConfig`) and, with ``walk_run_walk.walk_steps``, the
walk → run → walk transitions (:class:`WalkRunWalkConfig`), besides the pelvis forces and
the simulation. ``validate()`` also checks that the gait design is feasible for the speed
(an :class:`~loco_drake.errors.InfeasibleError` naming the limit), so a bad speed is an
error before anything is simulated.

No ``from __future__ import annotations``: ``yaml_load_typed`` reads the field types.
"""

import dataclasses
import functools
import math
from dataclasses import dataclass, field

from loco_drake.errors import ConfigError
from loco_drake.experiments.config import (
    SimulationConfig,
    check_duration,
    check_finite_number,
    check_types,
    with_robot_fall_height,
)
from loco_drake.robots.config import load_robot_config
from loco_drake.running.joystick_targets import JoystickReference
from loco_drake.running.wb_gait import GaitScaling, running_gait_for_speed, scaled_gait_design
from loco_drake.running.wb_swing import RunningSwingParams
from loco_drake.tools.validation import (
    check_choice,
    check_fraction,
    check_nonnegative,
    check_positive,
)
from loco_drake.wbc.config import WbcConfig

#: Torque limit used for every joint when ``torque_limits="off"`` [N m].
UNLIMITED_TORQUE = 1.0e4
#: Speed limit used for every actuated joint when ``velocity_limits="off"`` [rad/s, m/s].
UNLIMITED_VELOCITY = 1.0e3
#: Pelvis height under which the bundled humanoid has fallen [m] (other robots: times their
#: ``length_scale``).
FALL_HEIGHT = 0.5
#: The joystick reference is integrated this long beyond the simulated time [s].
REFERENCE_MARGIN = 5.0


@dataclass
class JoystickConfig:
    """The virtual joystick (§6.8.2): the speed and yaw-rate profile of the nominal CoM path
    and the foot targets on it.

    Attributes:
        speed: target forward speed [m/s].
        start_speed: speed at t = 0 [m/s] (the CoM starts with it).
        ramp_start: start of the linear ramp from ``start_speed`` to ``speed`` [s].
        ramp_time: duration of the ramp [s].
        speed_points: if given, the speed profile instead of the ramp: rows ``[t s, v m/s]``,
            piecewise linear (``start_speed`` still sets the initial CoM speed).
        yaw_rate_points: yaw rate, piecewise constant, rows ``[t_start s, ω rad/s]``.
        step_width: lateral distance of the left and right targets [m].
        crossover_clearance: leg cross-over avoidance margin (Fig. 6.7) [m]; < 0: off.
        reference_leash: ``[along, across]`` [m]: at each touch-down the reference is
            re-anchored so that the measured CoM stays this close to where the nominal gait
            puts it (``[0, 0]``: integrated from the measured CoM every stance); empty: the
            time-anchored reference of §6.8.2.
    """

    speed: float = 2.0
    start_speed: float = 0.0
    ramp_start: float = 0.5
    ramp_time: float = 3.0
    speed_points: list[list[float]] = field(default_factory=list)
    yaw_rate_points: list[list[float]] = field(default_factory=list)
    step_width: float = 0.16
    crossover_clearance: float = -1.0
    reference_leash: list[float] = field(default_factory=list)

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        for name in ("speed", "start_speed", "ramp_start", "ramp_time", "step_width"):
            check_nonnegative(f"joystick.{name}", getattr(self, name))
        check_finite_number("joystick.crossover_clearance", self.crossover_clearance)
        if self.reference_leash and (
                len(self.reference_leash) != 2
                or not all(math.isfinite(v) and v >= 0 for v in self.reference_leash)):
            raise ConfigError(f"joystick.reference_leash={self.reference_leash!r} must be "
                              "empty or [along >= 0, across >= 0] [m]")
        for i, row in enumerate(self.speed_points):
            if len(row) != 2 or not all(math.isfinite(v) for v in row) or row[1] < 0:
                raise ConfigError(f"joystick.speed_points[{i}]={row!r} must be [t, v >= 0]")
        for i, row in enumerate(self.yaw_rate_points):
            if len(row) != 2 or not all(math.isfinite(v) for v in row):
                raise ConfigError(f"joystick.yaw_rate_points[{i}]={row!r} must be "
                                  "[t_start, ω]")

    def make_reference(self, start_position, duration: float) -> JoystickReference:
        """The nominal CoM path from ``start_position`` [m] (x, y), integrated up to
        :data:`REFERENCE_MARGIN` beyond ``duration`` [s]."""
        points = [(0.0, self.start_speed), (self.ramp_start, self.start_speed),
                  (self.ramp_start + self.ramp_time, self.speed)]
        if self.speed_points:
            points = [tuple(r) for r in self.speed_points]
        return JoystickReference(start_position=start_position, speed_points=points,
                                 yaw_rate_points=[tuple(r) for r in self.yaw_rate_points],
                                 horizon=duration + REFERENCE_MARGIN)

    def crossover_margin(self) -> float | None:
        """``crossover_clearance`` [m], or None when the avoidance is off."""
        return self.crossover_clearance if self.crossover_clearance >= 0 else None

    def leash(self) -> tuple | None:
        """``reference_leash`` as ``(along, across)`` [m], or None (time-anchored)."""
        return tuple(self.reference_leash) if self.reference_leash else None


@dataclass
class ScaledGaitDesignConfig:
    """The gait design of §6.7.1, TORO's (§6.8.2) scaled to the robot's straight-leg
    CoM–sole distance (see :mod:`loco_drake.running.wb_gait`).

    Attributes:
        flight_fraction: f_flight = T_f / (T_s + T_f) of (6.49), (6.52) [-], in (0, 1).
        touchdown_leg_ratio: l_leg,TD,max over the straight-leg CoM–sole distance [-],
            in (0, 1].
        apex_above_touchdown: Δz_TD,apex,nominal [m].
        design_speed: speed the gait is designed for [m/s]; 0: the joystick's ``speed``.
        leg_length_limit: the active touch-down height reduction (6.53).
    """

    flight_fraction: float = 0.5
    touchdown_leg_ratio: float = 0.97
    apex_above_touchdown: float = 0.06
    design_speed: float = 0.0
    leg_length_limit: bool = True

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        if not check_positive("gait.flight_fraction", self.flight_fraction) < 1.0:
            raise ConfigError(f"gait.flight_fraction={self.flight_fraction!r} must be < 1")
        if not check_positive("gait.touchdown_leg_ratio", self.touchdown_leg_ratio) <= 1.0:
            raise ConfigError(f"gait.touchdown_leg_ratio={self.touchdown_leg_ratio!r} must "
                              "be <= 1")
        check_positive("gait.apex_above_touchdown", self.apex_above_touchdown)
        check_nonnegative("gait.design_speed", self.design_speed)

    @property
    def scaling(self) -> GaitScaling:
        """The TORO → model gait scaling (validates its fields)."""
        return GaitScaling(self.flight_fraction, self.touchdown_leg_ratio,
                           self.apex_above_touchdown)

    def speed_for(self, joystick_speed: float) -> float:
        """Speed the gait is designed for [m/s]: ``design_speed``, or ``joystick_speed``
        when it is 0."""
        return self.design_speed if self.design_speed > 0 else joystick_speed


#: Choices of :attr:`BidPlannerConfig.stance_point`.
STANCE_POINTS = ("sole", "ankle")


@dataclass
class BidPlannerConfig:
    """The BID planner's preview and command (§6.4–§6.6).

    Attributes:
        terminal: terminal constraint of the preview, ``"velocity"``, ``"periodic"`` or
            ``"stop"``.
        num_stances: previewed stances N [-] (an integer >= 2).
        project_to_leg: command the point-foot projection (6.46) of the force.
        replan_period: [s] solve the preview at most this often between touch-downs and
            take-offs (which always replan), sampling the last plan in between; 0: every
            control tick (the thesis). With the default 10 ms every running preset (flat,
            fast, hop, push, turn, walk-run-walk) keeps its steady speed within 0.006 m/s,
            its flight fraction within 0.006 and its largest foothold error within 1 mm
            above (and up to 12 mm below) that of per-tick replanning.
        stance_point: where on each foot the BID model's point foot is, i.e. the measured
            foothold, the point the leg force is focused through (the centre of pressure
            the plan asks for) and the point the swing aims at the target: ``"sole"``
            the sole frame's origin (the centre of the sole), ``"ankle"`` the origin of the
            foot body (the ankle on the bundled robots) projected onto the sole plane.
            Below the ankle the focused force has no lever about the ankle pitch axis
            from its vertical part, which keeps the ankle within its torque limit.
    """

    terminal: str = "velocity"
    num_stances: int = 3
    project_to_leg: bool = False
    replan_period: float = 0.01
    stance_point: str = "sole"

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_choice("planner.terminal", self.terminal, ("velocity", "periodic", "stop"))
        if self.num_stances < 2:
            raise ConfigError(f"planner.num_stances={self.num_stances!r} must be an integer "
                              ">= 2")
        check_nonnegative("planner.replan_period", self.replan_period)
        check_choice("planner.stance_point", self.stance_point, STANCE_POINTS)


@dataclass
class RunningSwingConfig:
    """The swing feet of running and the touch-down they land at.

    Attributes:
        clearance: sole height above the floor at mid-swing [m].
        arrival_lead: the swing reference lands this long before the predicted touch-down
            [s] (the sole lags its reference).
        touchdown_sole_height: > 0: the touch-down also waits until the landing sole is this
            close to the floor [m] (or the CoM is 5 cm below z_TD); 0: the CoM alone decides
            (the thesis' rule).
        touchdown_speed: [m/s] the swing reference reaches the floor descending at this
            speed (0: at rest).
    """

    clearance: float = 0.12
    arrival_lead: float = 0.0
    touchdown_sole_height: float = 0.0
    touchdown_speed: float = 0.0

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_positive("swing.clearance", self.clearance)
        check_nonnegative("swing.arrival_lead", self.arrival_lead)
        check_nonnegative("swing.touchdown_sole_height", self.touchdown_sole_height)
        check_nonnegative("swing.touchdown_speed", self.touchdown_speed)

    def params(self) -> RunningSwingParams:
        """The running planner's swing-foot parameters."""
        return RunningSwingParams(clearance=self.clearance, arrival_lead=self.arrival_lead,
                                  touchdown_speed=self.touchdown_speed)


@dataclass
class RunningObserverConfig:
    """The disturbance observer (5.68)–(5.76) of running: the unknown force on the CoM
    from the measured contact force, left to the perturbation in stance (see
    :class:`~loco_drake.systems.running_controller.WholeBodyRunningPlanner`).

    Attributes:
        enabled: run the observer.
        preview: the BID preview also plans with the estimate as a known constant force
            (``preview_perturbation`` of the planner: flights, focusing and foot targeting
            in the perturbed dynamics); False: only the stance force leaves it to the
            perturbation. Off by default: in the whole-body runs of ``push`` at 2 m/s the
            previewed push makes the gait lean into it further than the legs reach and the
            robot falls after the first push (see the ``push`` preset).
        stance_share: share of the estimate the previewed stance profiles lean into [-], in
            [0, 1] (the rest is left to the soles' centre of pressure; the previewed flights
            use all of it).
        gain: k_F of the observer [1/s].
    """

    enabled: bool = False
    preview: bool = False
    stance_share: float = 1.0
    gain: float = 10.0

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_positive("observer.gain", self.gain)
        check_fraction("observer.stance_share", self.stance_share)


@dataclass
class WalkRunWalkConfig:
    """Walk → run → walk (:mod:`loco_drake.experiments.walk_run_walk`): the robot starts
    standing and walks with DCM walking (ch. 5); the single support of walking step
    ``walk_steps`` is the first BID stance (the launch); the run follows the joystick; at
    the first running touch-down after ``handover_after`` (plus ``handover_delay``) DCM
    walking takes over and stops the robot (the timing of the walk is checked against the
    launch only with ``walk_steps`` > 0).

    Attributes:
        walk_steps: 0: running only; else the walking step whose single support launches
            the run [-] (an integer >= 2).
        step_length: length of the walking steps [m].
        step_time: duration of a walking step [s].
        double_support: double support of a walking step [s], < ``step_time``.
        handover_after: the hand-over back to walking follows the first running touch-down
            after this time [s] (later than the launch).
        handover_delay: the hand-over is this long after that touch-down [s].
        max_step: longest step of the walk after the run [m].
    """

    walk_steps: int = 0
    step_length: float = 0.3
    step_time: float = 0.8
    double_support: float = 0.2
    handover_after: float = 0.0
    handover_delay: float = 0.0
    max_step: float = 0.4

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        if self.walk_steps < 0 or self.walk_steps == 1:
            raise ConfigError(f"walk_run_walk.walk_steps={self.walk_steps!r} must be 0 (no "
                              "walking) or an integer >= 2 (the launch step of the walk)")
        for name in ("step_length", "step_time", "double_support", "max_step"):
            check_positive(f"walk_run_walk.{name}", getattr(self, name))
        for name in ("handover_after", "handover_delay"):
            check_nonnegative(f"walk_run_walk.{name}", getattr(self, name))
        if not self.walk_steps:
            return
        if self.double_support >= self.step_time:
            raise ConfigError(f"walk_run_walk.double_support={self.double_support!r} must be "
                              f"< walk_run_walk.step_time={self.step_time!r}")
        if self.handover_after <= self.launch_time:
            raise ConfigError(f"walk_run_walk.handover_after={self.handover_after!r} must be "
                              f"after the launch at {self.launch_time:.3f} s")

    @property
    def launch_time(self) -> float:
        """Start of the first BID stance [s]: the single support of walking step
        ``walk_steps`` (0 without walking)."""
        if not self.walk_steps:
            return 0.0
        return self.walk_steps * self.step_time + self.double_support


@dataclass
class RunScenario:
    """A whole-body running run.

    Attributes:
        name: scenario name (metrics, output folder).
        description: one line for ``loco-drake scenarios``.
        robot: bundled robot name or robot YAML path.
        joystick: the virtual joystick: speed profile, yaw rate, foot targets, leash.
        gait: the gait design (6.49)-(6.53) scaled to the robot, with the torque limits
            off (the thesis' setting).
        torque_limited_gait: the gait design used instead of ``gait`` with
            ``torque_limits: model``: short, low flights (f_flight 0.45, 0.025 m apex above
            touch-down) and straight legs at touch-down, so that the stance force the BID
            plan asks for stays within what the knees and ankles can deliver (the mean
            stance force is ``m g / (1 - f_flight)``; the knee's lever arm grows as the leg
            bends, and a lower apex means a slower touch-down and less bending in
            stance).
        planner: the BID planner's preview and command.
        swing: the swing feet and the touch-down rule.
        observer: the disturbance observer.
        walk_run_walk: walking before and after the run (off with ``walk_steps`` 0).
        torque_limits: ``"model"`` (the robot's) or ``"off"`` (every joint
            :data:`UNLIMITED_TORQUE`, as in the thesis' TORO runs).
        velocity_limits: ``"model"`` (the robot's joint speed limits, which the QP's ACA
            rows keep) or ``"off"`` (every actuated joint :data:`UNLIMITED_VELOCITY`, as
            in the thesis' 5 m/s run; the position limits stay).
        forces: rows ``[t_start s, t_end s, F_x N, F_y N, F_z N]`` on the pelvis.
        duration: simulated time [s].
        simulation: plant (discrete SAP) and the QP, planner and gait-state-machine period.
        pipelined_controller: compute the QP in a second process, overlapping the plant
            step (one control period more actuation latency; see ``WholeBodyController``);
            None (the default): pipelined on a machine with 2 or more CPU cores,
            synchronous otherwise (:func:`~loco_drake.wbc.pipeline.resolve_pipelined`).
        fall_height: pelvis height under which the robot has fallen [m] (None:
            :data:`FALL_HEIGHT` times the robot's ``length_scale``, see
            :func:`robot_defaults`).
        wbc: whole-body QP parameters.
    """

    name: str = "flat"
    description: str = ""
    robot: str = "loco_humanoid"
    joystick: JoystickConfig = field(default_factory=JoystickConfig)
    gait: ScaledGaitDesignConfig = field(default_factory=ScaledGaitDesignConfig)
    torque_limited_gait: ScaledGaitDesignConfig = field(
        default_factory=lambda: ScaledGaitDesignConfig(
            flight_fraction=0.45, touchdown_leg_ratio=1.0, apex_above_touchdown=0.025))
    planner: BidPlannerConfig = field(default_factory=BidPlannerConfig)
    swing: RunningSwingConfig = field(default_factory=RunningSwingConfig)
    observer: RunningObserverConfig = field(default_factory=RunningObserverConfig)
    walk_run_walk: WalkRunWalkConfig = field(default_factory=WalkRunWalkConfig)
    torque_limits: str = "off"  # as in the thesis' running simulations (§6.8.2)
    velocity_limits: str = "model"
    forces: list[list[float]] = field(default_factory=list)
    duration: float = 10.0
    simulation: SimulationConfig = field(default_factory=SimulationConfig)
    pipelined_controller: bool | None = None
    fall_height: float | None = None
    wbc: WbcConfig = field(default_factory=WbcConfig)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field (an
        :class:`~loco_drake.errors.InfeasibleError` for a speed the gait design cannot
        make feasible)."""
        check_types(self)
        check_duration("duration", self.duration)
        if self.fall_height is not None:
            check_positive("fall_height", self.fall_height)
        check_choice("torque_limits", self.torque_limits, ("model", "off"))
        check_choice("velocity_limits", self.velocity_limits, ("model", "off"))
        for i, row in enumerate(self.forces):
            if len(row) != 5 or not all(math.isfinite(v) for v in row) or row[1] <= row[0]:
                raise ConfigError(f"forces[{i}]={row!r} must be [t_start, t_end > t_start, "
                                  "F_x, F_y, F_z]")
        for part in (self.joystick, self.gait, self.torque_limited_gait, self.planner,
                     self.swing, self.observer,
                     self.walk_run_walk, self.simulation, self.wbc):
            part.validate()
        self.check_feasible()

    def check_feasible(self) -> None:
        """Raise :class:`~loco_drake.errors.InfeasibleError` (naming the gait-design limit)
        unless the gait design of the robot is feasible at :attr:`gait_speed`."""
        design = scaled_gait_design(_straight_leg_length_of(self.robot),
                                    self.active_gait.scaling)
        running_gait_for_speed(design, self.gait_speed)

    @property
    def active_gait(self) -> ScaledGaitDesignConfig:
        """The gait design of this run: ``torque_limited_gait`` with the model's torque
        limits, ``gait`` with them off."""
        return self.torque_limited_gait if self.torque_limits == "model" else self.gait

    @property
    def gait_speed(self) -> float:
        """Speed the gait design is made for [m/s]."""
        return self.active_gait.speed_for(self.joystick.speed)

    def robot_config(self):
        """The robot config, with the torque limit of every actuated joint of its model
        :data:`UNLIMITED_TORQUE` when ``torque_limits="off"`` (not only of the joints its
        ``torque_limits`` lists), and its speed limit :data:`UNLIMITED_VELOCITY` when
        ``velocity_limits="off"``."""
        from loco_drake.robots.model import model_actuated_joints

        robot = load_robot_config(self.robot)
        if self.torque_limits == "off":
            robot = dataclasses.replace(robot, torque_limits=dict.fromkeys(
                model_actuated_joints(robot), UNLIMITED_TORQUE))
        if self.velocity_limits == "off":
            robot = dataclasses.replace(robot, velocity_limits=dict.fromkeys(
                model_actuated_joints(robot), UNLIMITED_VELOCITY))
        return robot

    def gait_design(self, robot):
        """``(design, gait)``: the gait design (6.49)-(6.53) of :attr:`active_gait` scaled
        to ``robot`` and its running gait at :attr:`gait_speed`.

        Raises:
            InfeasibleError: a speed the design cannot make feasible.
        """
        design = scaled_gait_design(straight_leg_length(robot), self.active_gait.scaling)
        return design, running_gait_for_speed(design, self.gait_speed)

    def make_reference(self, start_position) -> JoystickReference:
        """The joystick's nominal CoM path from ``start_position`` [m] over the run."""
        return self.joystick.make_reference(start_position, self.duration)


@functools.lru_cache(maxsize=8)
def _straight_leg_length_of(robot: str) -> float:
    """:func:`straight_leg_length` of the robot config ``robot`` (a bundled name or a path),
    computed once per process: every validation checks the gait's feasibility."""
    return straight_leg_length(load_robot_config(robot))


def straight_leg_length(robot) -> float:
    """CoM–sole distance [m] of ``robot`` standing with straight legs."""
    from pydrake.multibody.plant import MultibodyPlant

    from loco_drake.robots.model import AddHumanoid, nominal_positions

    plant = MultibodyPlant(0.0)
    instance = AddHumanoid(plant, robot)
    plant.Finalize()
    straight = dataclasses.replace(robot, nominal_posture={})
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, nominal_positions(plant, straight, instance))
    com = plant.CalcCenterOfMassPositionInWorld(context, [instance])
    sole = plant.GetFrameByName(robot.left_sole_frame, instance).CalcPoseInWorld(context)
    return float(com[2] - sole.translation()[2])


def robot_defaults(scenario: RunScenario, robot) -> RunScenario:
    """``scenario`` with ``fall_height`` (if None) set to :data:`FALL_HEIGHT` times
    ``robot.length_scale`` (exactly :data:`FALL_HEIGHT` for the bundled robots)."""
    return with_robot_fall_height(scenario, FALL_HEIGHT, robot)
