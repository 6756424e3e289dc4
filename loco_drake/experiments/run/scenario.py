"""The whole-body running experiment's config (thesis §6.8.2).

:class:`RunScenario` holds the joystick, the gait design (6.49)-(6.53), the BID planner and
observer options, the pelvis forces and, with ``walk_steps``, the walk → run → walk
transitions. ``validate()`` also checks that the gait design is feasible for the speed
(an :class:`~loco_drake.errors.InfeasibleError` naming the limit), so a bad speed is an
error before anything is simulated.

No ``from __future__ import annotations``: ``yaml_load_typed`` reads the field types.
"""

import dataclasses
import functools
import math
from dataclasses import dataclass, field

from loco_drake.errors import ConfigError
from loco_drake.experiments.config import SimulationConfig, check_duration, check_types
from loco_drake.robots.config import load_robot_config
from loco_drake.running.joystick_targets import JoystickReference
from loco_drake.running.wb_gait import GaitScaling, running_gait_for_speed, scaled_gait_design
from loco_drake.tools.validation import check_choice, check_fraction, check_positive
from loco_drake.wbc.config import WbcConfig

#: Torque limit used for every joint when ``torque_limits="off"`` [N m].
UNLIMITED_TORQUE = 1.0e4


@dataclass
class RunScenario:
    """A whole-body running run.

    Attributes:
        name: scenario name (metrics, output folder).
        description: one line for ``loco-drake scenarios``.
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
            reach and the robot falls after the first push (see the ``push`` preset).
        observer_stance_share: share in [0, 1] of the estimate the previewed stance
            profiles lean into (the rest is left to the soles' centre of pressure; the
            previewed flights use all of it).
        observer_gain: k_F of the observer [1/s].
        duration: simulated time [s].
        simulation: plant (discrete SAP) and the QP, planner and gait-state-machine period.
        fall_height: pelvis height under which the robot has fallen [m].
        wbc: whole-body QP parameters.
        walk_steps: > 0: walk → run → walk (:mod:`loco_drake.experiments.walk_run_walk`):
            the robot starts standing and walks with DCM walking (ch. 5); the single support
            of walking step ``walk_steps`` is the first BID stance (the launch); the run
            follows the joystick; at the first running touch-down after ``handover_after``
            [s] (plus ``handover_delay``) DCM walking takes over and stops the robot.
        walk_step_length, walk_step_time, walk_double_support: walking steps [m, s, s].
        handover_after, handover_delay: the hand-over back to walking [s].
        walk_max_step: longest step of the walk after the run [m].
    """

    name: str = "flat"
    description: str = ""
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
    simulation: SimulationConfig = field(default_factory=SimulationConfig)
    fall_height: float = 0.5
    wbc: WbcConfig = field(default_factory=WbcConfig)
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
        """Raise :class:`ConfigError` naming the first invalid field (an
        :class:`~loco_drake.errors.InfeasibleError` for a speed the gait design cannot
        make feasible)."""
        check_types(self)
        for name in ("speed", "start_speed", "ramp_start", "ramp_time", "design_speed",
                     "step_width", "swing_arrival_lead", "touchdown_sole_height"):
            value = getattr(self, name)
            if not math.isfinite(value) or value < 0:
                raise ConfigError(f"{name}={value!r} must be a finite number >= 0")
        check_duration("duration", self.duration)
        for name in ("fall_height", "swing_clearance", "observer_gain"):
            check_positive(name, getattr(self, name))
        check_choice("torque_limits", self.torque_limits, ("model", "off"))
        check_fraction("observer_stance_share", self.observer_stance_share)
        check_choice("terminal", self.terminal, ("velocity", "periodic", "stop"))
        self._validate_rows()
        if self.walk_steps < 0 or self.walk_steps == 1:
            raise ConfigError(f"walk_steps={self.walk_steps!r} must be 0 (no walking) or an "
                              "integer >= 2 (the launch step of the walk)")
        if self.walk_steps:
            self._validate_walking()
        self.simulation.validate()
        self.wbc.validate()
        self.check_feasible()

    def _validate_rows(self) -> None:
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

    def _validate_walking(self) -> None:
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

    def check_feasible(self) -> None:
        """Raise :class:`~loco_drake.errors.InfeasibleError` (naming the gait-design limit)
        unless the gait design of the robot is feasible at :attr:`gait_speed`."""
        design = scaled_gait_design(_straight_leg_length_of(self.robot), self.scaling)
        running_gait_for_speed(design, self.gait_speed)

    @property
    def scaling(self) -> GaitScaling:
        """The TORO → model gait scaling (validates its fields)."""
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

    def robot_config(self):
        """The robot config, with every torque limit :data:`UNLIMITED_TORQUE` when
        ``torque_limits="off"``."""
        robot = load_robot_config(self.robot)
        if self.torque_limits == "off":
            robot = dataclasses.replace(
                robot, torque_limits={k: UNLIMITED_TORQUE for k in robot.torque_limits})
        return robot

    def gait_design(self, robot):
        """``(design, gait)``: the gait design (6.49)-(6.53) scaled to ``robot`` and its
        running gait at :attr:`gait_speed`.

        Raises:
            InfeasibleError: a speed the design cannot make feasible.
        """
        design = scaled_gait_design(straight_leg_length(robot), self.scaling)
        return design, running_gait_for_speed(design, self.gait_speed)

    def make_reference(self, start_position) -> JoystickReference:
        """The joystick's nominal CoM path."""
        points = [(0.0, self.start_speed), (self.ramp_start, self.start_speed),
                  (self.ramp_start + self.ramp_time, self.speed)]
        if self.speed_points:
            points = [tuple(r) for r in self.speed_points]
        return JoystickReference(start_position=start_position, speed_points=points,
                                 yaw_rate_points=[tuple(r) for r in self.yaw_rate_points],
                                 horizon=self.duration + 5.0)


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
