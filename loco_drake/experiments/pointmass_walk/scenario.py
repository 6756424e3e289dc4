"""The point-mass walking experiment's config (thesis §5.4.1, Figs. 5.9–5.11).

No ``from __future__ import annotations``: ``yaml_load_typed`` reads the field types.
"""

from dataclasses import dataclass, field

from loco_drake.errors import ConfigError
from loco_drake.experiments.config import check_duration, check_types
from loco_drake.systems.perturbations import ForceInterval, VelocityPush
from loco_drake.tools.validation import as_finite_array, check_choice, check_positive
from loco_drake.walking.footsteps import FootstepPlan, straight_footholds
from loco_drake.walking.pointfoot_walking import PointFootWalkingParams
from loco_drake.world.terrain import Terrain

#: Terrains a scenario can name.
TERRAINS = ("flat", "crater")


@dataclass
class ForceConfig:
    """An unknown perturbation force (world frame) from ``start`` to ``end``.

    Attributes:
        start: [s] first instant.
        end: [s] end (> start).
        force: [N] the force (3,).
        ramp: grow linearly from 0 at ``start`` to ``force`` at ``end``, then hold.
    """

    start: float = 0.0
    end: float = 1.0
    force: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    ramp: bool = False

    def interval(self) -> ForceInterval:
        """The :class:`ForceInterval` of the perturbation schedule (validates)."""
        return ForceInterval(self.start, self.end, list(self.force), self.ramp)


@dataclass
class VelocityPushConfig:
    """A sudden change of the CoM velocity.

    Attributes:
        time: [s] instant of the push.
        delta_v: [m/s] the velocity change (3,).
    """

    time: float = 0.0
    delta_v: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])

    def push(self) -> VelocityPush:
        """The :class:`VelocityPush` of the perturbation schedule (validates)."""
        return VelocityPush(self.time, list(self.delta_v))


@dataclass
class PointMassWalkScenario:
    """A point-mass walking run: terrain, footsteps, controller and perturbations.

    Attributes:
        name: scenario name (for outputs).
        description: one line for ``loco-drake scenarios``.
        terrain: ``"flat"`` or ``"crater"`` (the crater of Fig. 5.9, −0.10 m to +0.50 m).
        num_steps: number of footholds, initial stance included.
        step_length: distance along the path between consecutive footholds [m].
        step_width: lateral distance between left and right footholds [m].
        step_time: duration of each step [s].
        mass: point mass [kg].
        dz_vrp: VRP height over the eCMP [m].
        k_xi: DCM tracking gain [1/s].
        preview_steps: steps previewed beyond the current one.
        step_adjustment: adjust the next foothold (§5.4.1).
        observer: estimate the perturbation force and lean against it (5.68–5.86).
        observer_gain: observer gain k_F [1/s] (time constant 1/k_F).
        observer_force_limit: clamp of the estimate's norm [N].
        control_period: planner/controller period [s].
        forces: unknown perturbation forces.
        pushes: sudden CoM velocity changes.
        duration: simulated time [s]; 0 means until the plan ends plus one step.
    """

    name: str = "flat"
    description: str = ""
    terrain: str = "flat"
    num_steps: int = 16
    step_length: float = 0.3
    step_width: float = 0.2
    step_time: float = 0.5
    mass: float = 60.0
    dz_vrp: float = 0.8
    k_xi: float = 4.0
    preview_steps: int = 4
    step_adjustment: bool = True
    observer: bool = True
    observer_gain: float = 20.0
    observer_force_limit: float = 500.0
    control_period: float = 0.001
    forces: list[ForceConfig] = field(default_factory=list)
    pushes: list[VelocityPushConfig] = field(default_factory=list)
    duration: float = 0.0

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_types(self)
        check_choice("terrain", self.terrain, TERRAINS)
        if self.num_steps < 3:
            raise ConfigError(f"num_steps={self.num_steps!r} must be an integer >= 3")
        for name in ("step_length", "step_width", "step_time", "mass", "observer_gain",
                     "observer_force_limit", "control_period"):
            check_positive(name, getattr(self, name))
        check_duration("duration", self.duration, allow_zero=True)
        self.controller_params()  # validates dz_vrp, k_xi, preview_steps
        for i, force in enumerate(self.forces):
            _check_item(f"forces[{i}]", force, ForceConfig)
            as_finite_array(f"forces[{i}].force", force.force, (3,))
            force.interval()
        for i, push in enumerate(self.pushes):
            _check_item(f"pushes[{i}]", push, VelocityPushConfig)
            as_finite_array(f"pushes[{i}].delta_v", push.delta_v, (3,))
            push.push()

    def controller_params(self) -> PointFootWalkingParams:
        """The walking controller's parameters."""
        return PointFootWalkingParams(
            mass=self.mass, dz_vrp=self.dz_vrp, k_xi=self.k_xi,
            preview_steps=self.preview_steps, step_adjustment=self.step_adjustment,
        )

    def make_terrain(self) -> Terrain:
        """The ground of this scenario."""
        return Terrain.crater() if self.terrain == "crater" else Terrain.flat()

    def make_plan(self, terrain: Terrain) -> FootstepPlan:
        """Footholds preplanned on the known 3D ground (black points of Fig. 5.9)."""
        footholds, sides = straight_footholds(
            self.num_steps, self.step_length, self.step_width, terrain.height
        )
        return FootstepPlan(footholds, sides, self.step_time)

    @property
    def end_time(self) -> float:
        """Simulated time [s]."""
        if self.duration > 0:
            return self.duration
        return (self.num_steps + 1) * self.step_time


def _check_item(name: str, item, kind) -> None:
    """``item`` is a ``kind`` whose fields hold values of their types."""
    if not isinstance(item, kind):
        raise ConfigError(f"{name}={item!r} must be a {kind.__name__}")
    check_types(item, f"{name}.")
