"""The whole-body walking experiment's config.

No ``from __future__ import annotations``: ``yaml_load_typed`` reads the field types.
"""

import math
from dataclasses import dataclass, field

from loco_drake.errors import ConfigError
from loco_drake.experiments.config import (
    PushConfig,
    SimulationConfig,
    check_duration,
    check_types,
)
from loco_drake.experiments.model_errors import ModelErrorsConfig
from loco_drake.tools.validation import check_choice, check_nonnegative, check_positive
from loco_drake.walking import footstep_generation as steps
from loco_drake.walking.swing import SwingParams
from loco_drake.walking.walking_plan import WalkingPlanParams
from loco_drake.wbc.config import WbcConfig

FOOTSTEP_KINDS = ("straight", "curved", "turn_in_place", "stairs", "velocity")
#: [m] step length, tread length, swing clearance and fall height of the bundled humanoid
#: (leg length :data:`~loco_drake.robots.config.REFERENCE_LEG_LENGTH`); other robots get
#: them scaled by their leg length (:func:`robot_defaults`).
STEP_LENGTH, TREAD_LENGTH, SWING_CLEARANCE, FALL_HEIGHT = 0.25, 0.32, 0.08, 0.5


def _check_finite(name: str, value) -> None:
    if not math.isfinite(value):
        raise ConfigError(f"{name}={value!r} must be finite")


@dataclass
class FootstepsConfig:
    """The footstep plan: its path, its footholds and the timing of its steps.

    Attributes:
        kind: ``"straight"``, ``"curved"``, ``"turn_in_place"``, ``"stairs"`` or
            ``"velocity"`` (footsteps generated online from a velocity command).
        num_steps: footholds of the plan, the initial and final stance included (≥ 4).
        step_length: [m] distance between consecutive footholds along the path (None:
            :data:`STEP_LENGTH` scaled to the robot, see :func:`robot_defaults`).
        turn_radius: [m] path radius of ``"curved"`` (> 0 turns left).
        yaw_per_step: [rad] heading change per pair of steps of ``"turn_in_place"``.
        stair_heights: [m] height changes of ``"stairs"`` (None: those of Fig. 5.12 scaled
            to the robot).
        tread_length: [m] tread length of ``"stairs"`` (None: :data:`TREAD_LENGTH` scaled
            to the robot).
        velocity_segments: rows ``[t_start s, v_x m/s, v_y m/s, ω_z rad/s]`` of the
            piecewise-constant command of ``"velocity"``.
        step_time: [s] duration of a step (double plus single support).
        double_support_time: [s] weight transfer at the start of each step.
    """

    kind: str = "straight"
    num_steps: int = 14
    step_length: float | None = None
    turn_radius: float = 1.5
    yaw_per_step: float = 0.35
    stair_heights: list[float] | None = None
    tread_length: float | None = None
    velocity_segments: list[list[float]] = field(default_factory=list)
    step_time: float = 0.8
    double_support_time: float = 0.2

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_choice("footsteps.kind", self.kind, FOOTSTEP_KINDS)
        if self.num_steps < 4:
            raise ConfigError(f"footsteps.num_steps={self.num_steps!r} must be an integer >= 4")
        for name in ("step_length", "step_time", "double_support_time", "tread_length"):
            if getattr(self, name) is not None:
                check_positive(f"footsteps.{name}", getattr(self, name))
        for name in ("turn_radius", "yaw_per_step"):
            _check_finite(f"footsteps.{name}", getattr(self, name))
        for i, height in enumerate(self.stair_heights or ()):
            _check_finite(f"footsteps.stair_heights[{i}]", height)
        for i, row in enumerate(self.velocity_segments):
            if len(row) != 4 or not all(math.isfinite(v) for v in row):
                raise ConfigError(f"footsteps.velocity_segments[{i}]={row!r} must be 4 finite "
                                  "numbers")
        if self.kind == "velocity" and not self.velocity_segments:
            raise ConfigError("footsteps.kind='velocity' needs footsteps.velocity_segments")

    @property
    def timing(self) -> dict:
        """``step_time`` and ``double_support_time`` as keyword arguments of the footstep
        generators."""
        return {"step_time": self.step_time, "double_support_time": self.double_support_time}


@dataclass
class DcmWalkingConfig:
    """The DCM walking planner: eCMP/VRP waypoints, the DCM over a receding preview, its
    tracking and the step adjustment.

    Attributes:
        k_xi: [1/s] DCM tracking gain (5.61).
        preview_steps: steps previewed by the planner (≥ 3).
        step_adjustment: adjust the next foothold (5.64)–(5.67).
        adjustment_freeze_time: [s] the adjusted foothold is held in the last part of the
            swing (≥ 0).
        heel_offset: [m] eCMP heel point from the sole centre along the foot.
        toe_offset: [m] eCMP toe point from the sole centre along the foot.
        com_height_offset: [m] CoM (VRP) height relative to the nominal stance's; < 0 walks
            with more bent knees (stairs, long steps: the legs keep their reach in double
            support).  The robot starts in the nominal stance and sinks during the first
            (standing) step.
        planner_period: [s] replan period of the DCM planner (step adjustment included) and
            of the swing-foot planner, and the period of the velocity footstep source.  The
            plans are sampled every control tick between replans (exact: they are closed
            form over the preview), and the CoM force uses each tick's CoM state.
    """

    k_xi: float = 3.0
    preview_steps: int = 3
    step_adjustment: bool = True
    adjustment_freeze_time: float = 0.05
    heel_offset: float = -0.03
    toe_offset: float = 0.05
    com_height_offset: float = 0.0
    planner_period: float = 0.01

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        for name in ("k_xi", "planner_period"):
            check_positive(f"dcm.{name}", getattr(self, name))
        for name in ("heel_offset", "toe_offset", "com_height_offset"):
            _check_finite(f"dcm.{name}", getattr(self, name))
        check_nonnegative("dcm.adjustment_freeze_time", self.adjustment_freeze_time)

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
            adjustment_freeze_time=self.adjustment_freeze_time,
            limits=steps.FootstepLimits.from_robot(robot))


@dataclass
class SwingConfig:
    """The swing feet.

    Attributes:
        clearance: [m] mid-swing height of the swing sole above the higher foothold
            (None: :data:`SWING_CLEARANCE` scaled to the robot).
    """

    clearance: float | None = None

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        if self.clearance is not None:
            check_positive("swing.clearance", self.clearance)

    def params(self) -> SwingParams:
        """The swing-foot planner's parameters."""
        return SwingParams(clearance=self.clearance)


@dataclass
class ObserverConfig:
    """The disturbance observer (5.68)–(5.76) and leaning against its estimate (5.77)–(5.86).

    Attributes:
        enabled: estimate the external force and lean against it.
        gain: [1/s] k_F of the observer (time constant 1/k_F).
    """

    enabled: bool = True
    gain: float = 10.0

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_positive("observer.gain", self.gain)


@dataclass
class LeanConfig:
    """A lateral force on the pelvis (+y), growing from 0 and then held (Fig. 5.16); it acts
    at ``push.height`` above the pelvis origin, like the push.

    Attributes:
        force: [N] the force once grown (0: none).
        start: [s] when it starts growing.
        ramp: [s] how long it grows from 0 to ``force``.
    """

    force: float = 0.0
    start: float = 1.0
    ramp: float = 10.0

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_positive("lean.ramp", self.ramp)
        check_nonnegative("lean.force", self.force)
        check_nonnegative("lean.start", self.start)

    @property
    def end(self) -> float:
        """[s] when the force has grown to ``force`` (then held)."""
        return self.start + self.ramp


def _pelvis_push() -> PushConfig:
    return PushConfig(force=0.0, direction="y", start=3.0, duration=0.1, height=0.0)


@dataclass
class WalkScenario:
    """A whole-body walking run.

    Attributes:
        name: scenario name (metrics, output folder).
        description: one line for ``loco-drake scenarios``.
        robot: bundled robot name or robot YAML path.
        footsteps: the footstep plan (path, footholds, step timing).
        dcm: the DCM walking planner (tracking gain, preview, step adjustment, eCMP
            offsets, CoM height, period).
        swing: the swing feet (clearance).
        observer: the disturbance observer and leaning.
        lean: the lateral lean force on the pelvis (Fig. 5.16).
        push: the pelvis push (``push.height`` [m] above the pelvis origin: the point of
            the push and of the lean force, one scheduled force).
        simulation: plant (discrete SAP) and whole-body QP period.
        pipelined_controller: compute the QP in a second process, overlapping the plant
            step (one control period more actuation latency; see ``WholeBodyController``);
            None (the default): pipelined on a machine with 2 or more CPU cores,
            synchronous otherwise (:func:`~loco_drake.wbc.pipeline.resolve_pipelined`).
        duration: [s] simulated time; 0: until 1.5 s after the last step begins.
        fall_height: [m] pelvis height above the ground under which the robot has fallen
            (None: :data:`FALL_HEIGHT` scaled to the robot).
        wbc: whole-body QP parameters.
        errors: how the simulated robot, floor and state measurement differ from the
            controller's model (none by default).
    """

    name: str = "flat"
    description: str = ""
    robot: str = "loco_humanoid"
    footsteps: FootstepsConfig = field(default_factory=FootstepsConfig)
    dcm: DcmWalkingConfig = field(default_factory=DcmWalkingConfig)
    swing: SwingConfig = field(default_factory=SwingConfig)
    observer: ObserverConfig = field(default_factory=ObserverConfig)
    lean: LeanConfig = field(default_factory=LeanConfig)
    push: PushConfig = field(default_factory=_pelvis_push)
    simulation: SimulationConfig = field(default_factory=SimulationConfig)
    pipelined_controller: bool | None = None
    duration: float = 0.0
    fall_height: float | None = None
    wbc: WbcConfig = field(default_factory=WbcConfig)
    errors: ModelErrorsConfig = field(default_factory=ModelErrorsConfig)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_types(self)
        if self.fall_height is not None:
            check_positive("fall_height", self.fall_height)
        check_duration("duration", self.duration, allow_zero=True)
        for part in (self.footsteps, self.dcm, self.swing, self.observer, self.lean,
                     self.push, self.simulation, self.wbc, self.errors):
            part.validate()


def robot_defaults(scenario: "WalkScenario", robot) -> "WalkScenario":
    """``scenario`` with every length left None set from the robot: :data:`STEP_LENGTH`,
    :data:`TREAD_LENGTH`, the Fig. 5.12 stair heights, :data:`SWING_CLEARANCE` and
    :data:`FALL_HEIGHT` times ``robot.length_scale`` (its leg length over the bundled
    humanoid's, exactly 1 for the bundled robots)."""
    import dataclasses

    scale = robot.length_scale
    footsteps = scenario.footsteps
    footsteps = dataclasses.replace(
        footsteps,
        step_length=_or_scaled(footsteps.step_length, STEP_LENGTH, scale),
        tread_length=_or_scaled(footsteps.tread_length, TREAD_LENGTH, scale),
        stair_heights=list(footsteps.stair_heights) if footsteps.stair_heights is not None
        else [scale * h for h in steps.FIG_5_12_HEIGHT_CHANGES])
    swing = dataclasses.replace(scenario.swing, clearance=_or_scaled(
        scenario.swing.clearance, SWING_CLEARANCE, scale))
    return dataclasses.replace(scenario, footsteps=footsteps, swing=swing,
                               fall_height=_or_scaled(scenario.fall_height, FALL_HEIGHT, scale))


def _or_scaled(value, default: float, scale: float) -> float:
    return float(value) if value is not None else default * scale
