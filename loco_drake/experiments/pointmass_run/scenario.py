"""Point-mass BID running scenarios (thesis §6.8.1, Figs. 6.7, 6.10–6.12).

``MakePointMassRunDiagram(scenario)`` wires the running gait state machine and the BID planner
around the point-mass biped, with a perturbation schedule; targets come from a virtual
joystick (``course="joystick"``) or from stepping stones (``course="stones"``).
:func:`~loco_drake.scenarios.pointmass_run_run.run_scenario` simulates it and returns the
metrics.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from math import sqrt

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from loco_drake.errors import ConfigError
from loco_drake.running import GRAVITY, BidPlannerParams
from loco_drake.scenarios.running_targets import (
    JoystickReference,
    JoystickTargets,
    PreplannedTargets,
)
from loco_drake.world.terrain import Terrain
from loco_drake.systems.bid_planner import AddBidPlanner
from loco_drake.systems.perturbations import ForceInterval, PerturbationSchedule, VelocityPush
from loco_drake.systems.pointmass_biped import AddPointMassBiped, PointMassBipedParams
from loco_drake.systems.running_gait import AddRunningGaitStateMachine
from loco_drake.tools.validation import check_choice, check_nonnegative, check_positive

#: Signals logged every LOG_PERIOD [s].
LOG_PERIOD = 0.002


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

    def __post_init__(self) -> None:
        if int(self.num_stones) != self.num_stones or self.num_stones < 4:
            raise ConfigError(f"num_stones={self.num_stones!r} must be an integer >= 4")
        check_positive("step_length", self.step_length)
        check_positive("half_size", self.half_size)
        for name in ("step_width", "height_range", "lateral_jitter", "length_jitter"):
            check_nonnegative(name, getattr(self, name))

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
class PointMassRunScenario:
    """A point-mass running run: course, gait, controller options and perturbations.

    Attributes:
        name: scenario name (for outputs).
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
        speed: joystick forward speed [m/s] (stones: initial CoM speed).
        start_speed: joystick speed at t = 0 [m/s]; it ramps linearly to ``speed`` over
            ``ramp_time`` [s] (and the CoM starts with ``start_speed``).
        ramp_time: duration of the ramp [s].
        yaw_rate_points: joystick yaw rate, piecewise constant ``[(t_start, ω [rad/s]), …]``.
        step_width: lateral distance between left and right targets [m].
        crossover_clearance: leg cross-over avoidance (Fig. 6.7) margin [m], or None (off).
        stones: stepping-stone course (``course="stones"``).
        forces: unknown perturbation forces.
        pushes: sudden CoM velocity changes.
        duration: simulated time [s].
        control_period: planner and gait-state-machine period [s].
        fall_height: CoM height above the floor of the current stance under which the point
            mass counts as fallen [m].
    """

    name: str = "flat"
    course: str = "joystick"
    mass: float = 50.0  # [kg]
    stance_time: float = 0.25  # [s]
    touchdown_height: float = 0.9  # [m]
    apex_height: float = 1.0  # [m]
    terminal: str = "periodic"
    num_stances: int = 3
    project_to_leg: bool = True
    max_touchdown_leg_length: float | None = None  # [m]
    speed: float = 2.0  # [m/s]
    start_speed: float | None = None  # [m/s], None: equal to speed
    ramp_time: float = 0.0  # [s]
    yaw_rate_points: list = field(default_factory=list)
    step_width: float = 0.2  # [m]
    crossover_clearance: float | None = None  # [m]
    stones: SteppingStonesConfig = field(default_factory=SteppingStonesConfig)
    forces: list[ForceInterval] = field(default_factory=list)
    pushes: list[VelocityPush] = field(default_factory=list)
    duration: float = 12.0  # [s]
    control_period: float = 1e-3  # [s]
    fall_height: float = 0.3  # [m]
    down_force_search: bool = False
    down_force_start: float = 2.0  # [s]
    down_force_bracket: tuple = (0.0, 2000.0)  # [N]
    down_force_tolerance: float = 10.0  # [N]

    def __post_init__(self) -> None:
        check_choice("course", self.course, {"joystick", "stones"})
        for name in ("duration", "fall_height"):
            check_positive(name, getattr(self, name))
        check_nonnegative("speed", self.speed)
        check_nonnegative("ramp_time", self.ramp_time)
        if self.start_speed is not None:
            check_nonnegative("start_speed", self.start_speed)
        check_nonnegative("step_width", self.step_width)
        check_nonnegative("down_force_start", self.down_force_start)
        check_positive("down_force_tolerance", self.down_force_tolerance)
        lo, hi = (float(v) for v in self.down_force_bracket)
        if not 0.0 <= lo < hi:
            raise ConfigError(
                f"down_force_bracket={self.down_force_bracket!r} must be 0 <= lo < hi"
            )
        self.controller_params()  # validates the gait fields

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
            period=self.control_period,
        )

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
            speed_points=points, yaw_rate_points=self.yaw_rate_points, horizon=self.duration + 5.0
        )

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
        fall = sqrt(2.0 * (self.apex_height - self.touchdown_height) / GRAVITY)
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


#: The stance time the thesis states for Fig. 6.12 (0.16 s), used by ``focus`` and
#: ``max-down-force``; the other scenarios use the default 0.25 s.
SHORT_STANCE_TIME = 0.16


def _perturbed(axis: int) -> PointMassRunScenario:
    force = [0.0, 0.0, 0.0]
    force[axis] = -50.0
    return PointMassRunScenario(
        name=f"perturb-{'xyz'[axis]}", forces=[ForceInterval(4.0, 8.0, force)]
    )


def _stones(lateral_force: float = 0.0) -> PointMassRunScenario:
    forces = [ForceInterval(3.0, 6.0, [0.0, lateral_force, 0.0])] if lateral_force else []
    return PointMassRunScenario(
        name="stones" if not lateral_force else "stones-perturbed",
        course="stones",
        speed=1.5,
        duration=10.0,
        forces=forces,
    )


SCENARIOS = {
    "flat": (
        lambda: PointMassRunScenario(name="flat", duration=6.0),
        "running at 2 m/s on flat ground, no perturbation",
    ),
    "perturb-x": (lambda: _perturbed(0), "Fig. 6.10: -50 N along x from 4 s to 8 s"),
    "perturb-y": (lambda: _perturbed(1), "Fig. 6.10: -50 N along y from 4 s to 8 s"),
    "perturb-z": (lambda: _perturbed(2), "Fig. 6.10: -50 N along z from 4 s to 8 s"),
    "stones": (_stones, "Fig. 6.11: running over 3D stepping stones"),
    "stones-perturbed": (
        lambda: _stones(3.0),
        "Fig. 6.11: stepping stones with a 3 N lateral force 3-6 s",
    ),
    "focus": (
        lambda: PointMassRunScenario(
            name="focus",
            project_to_leg=False,
            start_speed=0.0,
            ramp_time=2.0,
            duration=6.0,
            stance_time=SHORT_STANCE_TIME,
        ),
        "Fig. 6.12: unprojected forces, from rest to 2 m/s",
    ),
    "turn": (
        lambda: PointMassRunScenario(
            name="turn",
            speed=1.5,
            crossover_clearance=0.05,
            duration=10.0,
            yaw_rate_points=[(2.0, 1.5), (4.0, 0.0), (5.0, -1.5), (7.0, 0.0)],
        ),
        "Fig. 6.7: sharp turns with leg cross-over avoidance",
    ),
    "max-down-force": (
        lambda: PointMassRunScenario(
            name="max-down-force",
            duration=6.0,
            stance_time=SHORT_STANCE_TIME,
            down_force_search=True,
        ),
        "bisection for the strongest permanent downward force survived",
    ),
}


def make_scenario(name: str, **overrides) -> PointMassRunScenario:
    """A named scenario, with fields overridden (e.g. ``terminal="stop"``).

    ``lateral_force`` [N] is accepted for ``stones``: a lateral force from 3 s to 6 s.
    """
    check_choice("scenario", name, SCENARIOS.keys())
    lateral = overrides.pop("lateral_force", None)
    if lateral is not None:
        if name not in ("stones", "stones-perturbed"):
            raise ConfigError(f"lateral_force={lateral!r} applies to the stones scenarios only")
        scenario = _stones(float(lateral))
    else:
        scenario = SCENARIOS[name][0]()
    return dataclasses.replace(scenario, **overrides) if overrides else scenario


@dataclass
class PointMassRunDiagram:
    """The built diagram and the systems a run needs to read."""

    diagram: object
    plant: object
    gait: object
    planner: object
    perturbations: object
    targets: object
    terrain: Terrain
    logs: dict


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
    perturbations = builder.AddSystem(PerturbationSchedule(scenario.forces, scenario.pushes))
    perturbations.set_name("perturbations")
    builder.Connect(plant.GetOutputPort("state"), gait.GetInputPort("com_state"))
    builder.Connect(plant.GetOutputPort("state"), planner.GetInputPort("com_state"))
    builder.Connect(planner.GetOutputPort("gait_timing"), gait.GetInputPort("gait_timing"))
    builder.Connect(gait.GetOutputPort("gait_state"), planner.GetInputPort("gait_state"))
    for name in ("leg_force_desired", "foot_positions", "contact"):
        builder.Connect(planner.GetOutputPort(name), plant.GetInputPort(name))
    for name in ("external_force", "velocity_change"):
        builder.Connect(perturbations.GetOutputPort(name), plant.GetInputPort(name))
    logs = {
        name: LogVectorOutput(planner.GetOutputPort(name), builder, LOG_PERIOD)
        for name in (
            "leg_force_desired",
            "foot_positions",
            "contact",
            "aim_points",
            "targets",
            "phase",
            "diagnostics",
        )
    }
    logs["state"] = LogVectorOutput(plant.GetOutputPort("state"), builder, LOG_PERIOD)
    logs["leg_forces"] = LogVectorOutput(plant.GetOutputPort("leg_forces"), builder, LOG_PERIOD)
    logs["external_force"] = LogVectorOutput(
        perturbations.GetOutputPort("external_force"), builder, LOG_PERIOD
    )
    for name, sink in logs.items():
        sink.set_name(f"log_{name}")
    diagram = builder.Build()
    diagram.set_name("pointmass_run")
    return PointMassRunDiagram(diagram, plant, gait, planner, perturbations, targets, terrain, logs)


def pointmass_run_diagram():
    """The built point-mass running diagram of the ``perturb-x`` scenario (for rendering)."""
    return MakePointMassRunDiagram(make_scenario("perturb-x")).diagram
