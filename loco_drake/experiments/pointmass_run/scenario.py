"""The point-mass running experiment's config (thesis §6.8.1, Figs. 6.7, 6.10–6.12).

:class:`PointMassRunScenario` holds the course (a virtual joystick on flat ground or
stepping stones), the gait and BID planner parameters and the perturbations; with
``down_force.search`` the run is preceded by the bisection for the strongest permanent
downward force survived (the ``max-down-force`` preset).

No ``from __future__ import annotations``: ``yaml_load_typed`` reads the field types.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.experiments.config import check_duration, check_types
from loco_drake.running import GRAVITY
from loco_drake.running.bid_params import BidPlannerParams
from loco_drake.running.joystick_targets import (
    JoystickReference,
    JoystickTargets,
    PreplannedTargets,
)
from loco_drake.systems.perturbations import ForceInterval, VelocityPush
from loco_drake.tools.validation import (
    as_finite_array,
    check_choice,
    check_nonnegative,
    check_positive,
)
from loco_drake.world.terrain import Terrain

#: End [s] of the permanent forces (the downward force of ``max-down-force``).
PERMANENT_END = 1e9
#: Start and end [s] of the lateral force ``lateral_force`` on the stepping stones.
LATERAL_FORCE_INTERVAL = (3.0, 6.0)


@dataclass
class SteppingStonesConfig:
    """A row of flat-topped stones (Fig. 6.11) with seeded random offsets.

    Attributes:
        num_stones: number of stones (footholds), the first one included.
        step_length: nominal x distance between consecutive stones [m].
        step_width: nominal lateral distance between left and right stones [m].
        height_range: stone top heights are uniform in ``[-h, h]`` [m] (the first is 0).
        lateral_jitter: lateral offsets uniform in ``[-j, j]`` [m].
        length_jitter: step-length offsets uniform in ``[-j, j]`` [m].
        half_size: half side of each square stone top [m].
        seed: random seed.
    """

    num_stones: int = 20
    step_length: float = 0.8  # [m]
    step_width: float = 0.2  # [m]
    height_range: float = 0.1  # [m]
    lateral_jitter: float = 0.05  # [m]
    length_jitter: float = 0.05  # [m]
    half_size: float = 0.1  # [m]
    seed: int = 3

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        if self.num_stones < 4:
            raise ConfigError(f"stones.num_stones={self.num_stones!r} must be an integer >= 4")
        check_positive("stones.step_length", self.step_length)
        check_positive("stones.half_size", self.half_size)
        for name in ("step_width", "height_range", "lateral_jitter", "length_jitter"):
            check_nonnegative(f"stones.{name}", getattr(self, name))

    def footholds(self) -> np.ndarray:
        """Stone centres (K, 3) [m]; stance 0 is a left foot at ``y = +step_width/2``."""
        rng = np.random.default_rng(self.seed)
        k = self.num_stones
        x = self.step_length * np.arange(k) + rng.uniform(-1, 1, k) * self.length_jitter
        sides = 1 - 2 * (np.arange(k) % 2)
        y = 0.5 * self.step_width * sides + rng.uniform(-1, 1, k) * self.lateral_jitter
        z = rng.uniform(-1, 1, k) * self.height_range
        x[0], y[0], z[0] = 0.0, 0.5 * self.step_width, 0.0
        return np.stack([x, y, z], axis=1)


@dataclass
class ForceIntervalConfig:
    """A constant unknown force ``force`` [N] (world frame) on the CoM from ``start`` to
    ``end`` [s] (a :class:`~loco_drake.systems.perturbations.ForceInterval`)."""

    start: float = 0.0
    end: float = 1.0
    force: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])

    def interval(self) -> ForceInterval:
        """The :class:`ForceInterval` (validates the fields)."""
        return ForceInterval(self.start, self.end, list(self.force))


@dataclass
class VelocityPushConfig:
    """A sudden change ``delta_v`` [m/s] of the CoM velocity at ``time`` [s] (a
    :class:`~loco_drake.systems.perturbations.VelocityPush`)."""

    time: float = 0.0
    delta_v: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])

    def push(self) -> VelocityPush:
        """The :class:`VelocityPush` (validates the fields)."""
        return VelocityPush(self.time, list(self.delta_v))


@dataclass
class DownForceConfig:
    """A permanent downward force on the point mass, and the search for the strongest one
    survived (thesis: 750 N).

    Attributes:
        search: before the run, bisect the strongest permanent downward force survived; the
            run is then the one at that force.
        start: start of the permanent downward force [s].
        bracket: ``[low, high]`` [N]: the search starts at ``high`` and doubles it while
            survived.
        tolerance: the search stops when the bracket is narrower [N].
        force: a permanent downward force [N] (> 0 pushes down) from ``start`` to the end
            (None: none).
    """

    search: bool = False
    start: float = 2.0
    bracket: list[float] = field(default_factory=lambda: [0.0, 2000.0])
    tolerance: float = 10.0
    force: float | None = None

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_nonnegative("down_force.start", self.start)
        if self.force is not None:
            check_nonnegative("down_force.force", self.force)
        check_positive("down_force.tolerance", self.tolerance)
        if len(self.bracket) != 2 or not (0.0 <= self.bracket[0] < self.bracket[1] < math.inf):
            raise ConfigError(f"down_force.bracket={self.bracket!r} must be [lo, hi] with "
                              "0 <= lo < hi")


@dataclass
class PointMassRunScenario:
    """A point-mass running run: course, gait, controller options and perturbations.

    Attributes:
        name: scenario name (for outputs).
        description: one line for ``loco-drake scenarios``.
        course: ``"joystick"`` (flat ground, targets from a virtual joystick) or ``"stones"``.
        mass: point mass [kg].
        stance_time: T_s [s].
        touchdown_height: Δz_TD [m].
        apex_height: Δz_apex above the next floor [m].
        terminal: preview terminal constraint, ``"periodic"``, ``"velocity"`` or ``"stop"``
            (see :class:`~loco_drake.running.bid_controller.BidPlannerParams`).
        num_stances: previewed stances N.
        project_to_leg: command the point-foot projection (6.46) of the desired force.
        max_touchdown_leg_length: enable the touch-down height reduction (6.53) [m].
        stance_from_flight_plan: at a touch-down keep the stance profile of the last flight
            plan, timed from the touch-down it predicted (see
            :class:`~loco_drake.running.bid_params.BidPlannerParams`; the stepping stones
            use it: their floor heights change every step, and a touch-down detected up to
            one period late otherwise leaves up to 17 mm of foothold error).
        speed: joystick forward speed [m/s] (stones: initial CoM speed).
        start_speed: joystick speed at t = 0 [m/s] (None: ``speed``); it ramps linearly to
            ``speed`` over ``ramp_time`` [s] (and the CoM starts with ``start_speed``).
        ramp_time: duration of the ramp [s].
        yaw_rate_points: joystick yaw rate, piecewise constant, rows ``[t_start s, ω rad/s]``.
        step_width: lateral distance between left and right targets [m].
        crossover_clearance: leg cross-over avoidance (Fig. 6.7) margin [m], or None (off).
        stones: stepping-stone course (``course="stones"``).
        forces: unknown perturbation forces.
        pushes: sudden CoM velocity changes.
        lateral_force: stones only: a lateral force [N] along y from 3 s to 6 s (Fig. 6.11).
        duration: simulated time [s].
        control_period: planner and gait-state-machine period [s].
        fall_height: CoM height above the floor of the current stance under which the point
            mass counts as fallen [m].
        down_force: the permanent downward force and its search.
    """

    name: str = "flat"
    description: str = ""
    course: str = "joystick"
    mass: float = 50.0  # [kg]
    stance_time: float = 0.25  # [s]
    touchdown_height: float = 0.9  # [m]
    apex_height: float = 1.0  # [m]
    terminal: str = "periodic"
    num_stances: int = 3
    project_to_leg: bool = True
    max_touchdown_leg_length: float | None = None  # [m]
    stance_from_flight_plan: bool = False
    speed: float = 2.0  # [m/s]
    start_speed: float | None = None  # [m/s], None: equal to speed
    ramp_time: float = 0.0  # [s]
    yaw_rate_points: list[list[float]] = field(default_factory=list)
    step_width: float = 0.2  # [m]
    crossover_clearance: float | None = None  # [m]
    stones: SteppingStonesConfig = field(default_factory=SteppingStonesConfig)
    forces: list[ForceIntervalConfig] = field(default_factory=list)
    pushes: list[VelocityPushConfig] = field(default_factory=list)
    lateral_force: float = 0.0  # [N]
    duration: float = 12.0  # [s]
    control_period: float = 1e-3  # [s]
    fall_height: float = 0.3  # [m]
    down_force: DownForceConfig = field(default_factory=DownForceConfig)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_types(self)
        check_choice("course", self.course, {"joystick", "stones"})
        check_duration("duration", self.duration)
        check_positive("fall_height", self.fall_height)
        check_positive("control_period", self.control_period)
        for name in ("speed", "ramp_time", "step_width"):
            check_nonnegative(name, getattr(self, name))
        if self.start_speed is not None:
            check_nonnegative("start_speed", self.start_speed)
        if self.crossover_clearance is not None and not math.isfinite(
                self.crossover_clearance):
            raise ConfigError(f"crossover_clearance={self.crossover_clearance!r} must be "
                              "finite or null")
        self.down_force.validate()
        self._validate_perturbations()
        self.stones.validate()
        self.controller_params()  # validates the gait fields

    def _validate_perturbations(self) -> None:
        as_finite_array("lateral_force", self.lateral_force, ())
        if self.lateral_force and self.course != "stones":
            raise ConfigError(f"lateral_force={self.lateral_force!r} applies to the stones "
                              f"course only (course={self.course!r})")
        as_finite_array("yaw_rate_points", np.reshape(self.yaw_rate_points, (-1, 2)),
                        (None, 2))
        for i, force in enumerate(self.forces):
            try:
                force.interval()
            except ConfigError as exc:
                raise ConfigError(f"forces[{i}]: {exc}") from exc
        for i, push in enumerate(self.pushes):
            try:
                push.push()
            except ConfigError as exc:
                raise ConfigError(f"pushes[{i}]: {exc}") from exc

    def controller_params(self) -> BidPlannerParams:
        """The BID planner's parameters."""
        return BidPlannerParams(
            mass=self.mass,
            stance_time=self.stance_time,
            touchdown_height=self.touchdown_height,
            apex_height=self.apex_height,
            num_stances=self.num_stances,
            terminal=self.terminal,
            project_to_leg=self.project_to_leg,
            max_touchdown_leg_length=self.max_touchdown_leg_length,
            stance_from_flight_plan=self.stance_from_flight_plan,
            period=self.control_period,
        )

    def force_intervals(self) -> list[ForceInterval]:
        """Every unknown force of the run: ``forces``, the lateral force and the permanent
        downward force (in that order)."""
        out = [f.interval() for f in self.forces]
        if self.lateral_force:
            out.append(ForceInterval(*LATERAL_FORCE_INTERVAL, [0.0, self.lateral_force, 0.0]))
        if self.down_force.force is not None:
            out.append(ForceInterval(self.down_force.start, PERMANENT_END,
                                     [0.0, 0.0, -float(self.down_force.force)]))
        return out

    def velocity_pushes(self) -> list[VelocityPush]:
        """The sudden CoM velocity changes."""
        return [p.push() for p in self.pushes]

    @property
    def initial_speed(self) -> float:
        """CoM speed at t = 0 [m/s]."""
        return self.speed if self.start_speed is None else self.start_speed

    def make_terrain(self) -> Terrain:
        """The ground: flat, or the stepping stones over a base 1 m below."""
        if self.course == "joystick":
            return Terrain.flat()
        feet = self.stones.footholds()
        h = self.stones.half_size
        return Terrain.stepping_stones(feet, np.full((feet.shape[0], 2), h), base=-1.0)

    def make_reference(self) -> JoystickReference:
        """The virtual joystick's nominal CoM path (``x_joystick`` of Fig. 6.10)."""
        points = [(0.0, self.initial_speed), (self.ramp_time, self.speed)]
        return JoystickReference(
            speed_points=points, yaw_rate_points=[tuple(r) for r in self.yaw_rate_points],
            horizon=self.duration + 5.0)

    def make_targets(self):
        """The target source of the planner."""
        if self.course == "stones":
            return PreplannedTargets(self.stones.footholds(), first_side=1)
        return JoystickTargets(
            self.make_reference(),
            self.step_width,
            first_side=1,
            crossover_clearance=self.crossover_clearance,
        )

    def initial_state(self) -> np.ndarray:
        """CoM at its apex, ``Δz_apex`` above the first floor, moving with the initial speed.

        Joystick: at the reference start (origin); stones: one flight before stone 0.
        """
        v = self.initial_speed
        fall = math.sqrt(2.0 * (self.apex_height - self.touchdown_height) / GRAVITY)
        if self.course == "stones":
            first = self.stones.footholds()[0]
            lead = 0.5 * self.stance_time
            return np.array(
                [first[0] - v * (fall + lead), 0.0, first[2] + self.apex_height, v, 0.0, 0.0]
            )
        return np.array([0.0, 0.0, self.apex_height, v, 0.0, 0.0])

    def initial_feet(self) -> np.ndarray:
        """Both feet under the initial CoM, half a step width to each side [m], (2, 3)."""
        x0 = self.initial_state()
        floor = self.stones.footholds()[0, 2] if self.course == "stones" else 0.0
        w = 0.5 * self.step_width
        return np.array([[x0[0], w, floor], [x0[0], -w, floor]])
