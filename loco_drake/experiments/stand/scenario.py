"""The standing-balance experiment's config.

No ``from __future__ import annotations``: ``yaml_load_typed`` reads the field types.
"""

from dataclasses import dataclass, field

from loco_drake.experiments.config import (
    PushConfig,
    SimulationConfig,
    check_duration,
    check_types,
    with_robot_fall_height,
)
from loco_drake.tools.validation import check_positive
from loco_drake.wbc.config import WbcConfig

#: [m] CoM height under which the bundled humanoid has fallen (other robots: times their
#: ``length_scale``).
FALL_HEIGHT = 0.55


def _torso_push() -> PushConfig:
    return PushConfig(force=0.0, direction="x", start=1.0, duration=0.1, height=0.25)


@dataclass
class StandScenario:
    """A standing-balance run.

    Attributes:
        name: Scenario name (metrics, output folder).
        description: One line for ``loco-drake scenarios``.
        robot: Bundled robot name or robot YAML path.
        duration: [s] simulated time.
        simulation: Plant (discrete SAP) and controller period.
        pipelined_controller: Compute the QP in a second process, overlapping the plant
            step (one control period more actuation latency; see ``WholeBodyController``);
            None (the default): pipelined on a machine with 2 or more CPU cores,
            synchronous otherwise (:func:`~loco_drake.wbc.pipeline.resolve_pipelined`).
        k_xi: [1/s] DCM tracking gain of (5.61)-(5.63).
        push: The torso push (``push.height`` [m] above the torso frame origin).
        fall_height: [m] CoM height under which the robot counts as fallen (None:
            :data:`FALL_HEIGHT` times the robot's ``length_scale``, see
            :func:`robot_defaults`).
        sim_joint_limits: The simulated plant enforces the URDF joint position limits
            (False only to verify the controller's own limit handling).
        log_period: [s] sampling period of the signal log.
        wbc: Whole-body QP parameters.
    """

    name: str = "still"
    description: str = ""
    robot: str = "loco_humanoid"
    duration: float = 10.0
    simulation: SimulationConfig = field(default_factory=SimulationConfig)
    pipelined_controller: bool | None = None
    k_xi: float = 3.0
    push: PushConfig = field(default_factory=_torso_push)
    fall_height: float | None = None
    sim_joint_limits: bool = True
    log_period: float = 0.005
    wbc: WbcConfig = field(default_factory=WbcConfig)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_types(self)
        check_duration("duration", self.duration)
        for name in ("k_xi", "log_period"):
            check_positive(name, getattr(self, name))
        if self.fall_height is not None:
            check_positive("fall_height", self.fall_height)
        self.simulation.validate()
        self.push.validate()
        self.wbc.validate()


def robot_defaults(scenario: StandScenario, robot) -> StandScenario:
    """``scenario`` with ``fall_height`` (if None) set to :data:`FALL_HEIGHT` times
    ``robot.length_scale`` (exactly :data:`FALL_HEIGHT` for the bundled robots)."""
    return with_robot_fall_height(scenario, FALL_HEIGHT, robot)
