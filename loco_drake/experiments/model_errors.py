"""Model and world errors: the simulated robot and floor differ from what the controller
knows, and its measurement of the state is late and noisy.

The controller, the CoM estimate, the disturbance observer and the planners are built from
the nominal robot description and the nominal (flat, z = 0) ground; a
:class:`ModelErrorsConfig` changes only the simulated side:

- the links' masses (``mass_scale``), the torso's mass and centre of mass, as parameters
  of the simulation's plant Context (:func:`apply_inertia_errors`);
- the floor: its height, tilt and friction (:func:`AddErroneousGround`; the robot starts
  standing on it);
- the state the controller side reads: ``controller_delay_steps`` control periods late
  (Drake's ``DiscreteTimeDelay``) and with Gaussian noise
  (:class:`~loco_drake.systems.state_noise.AdditiveStateNoise`), see
  :func:`AddMeasuredState`.

With the defaults nothing changes: the diagram is the nominal one.

No ``from __future__ import annotations``: ``yaml_load_typed`` reads the field types.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.experiments.config import check_finite_number, check_types
from loco_drake.tools.validation import check_nonnegative, check_positive

#: Largest floor tilt [deg] accepted (the planners assume level ground).
MAX_FLOOR_TILT_DEG = 15.0
#: Most control periods the measured state may lag.
MAX_CONTROLLER_DELAY_STEPS = 10


@dataclass
class StateNoiseConfig:
    """Gaussian noise on the measured state, drawn anew every control period.

    Attributes:
        position_std: [m or rad] on every generalized position but the floating base's
            quaternion (≥ 0).
        velocity_std: [m/s or rad/s] on every generalized velocity (≥ 0).
        seed: seed of the noise (integer ≥ 0).
    """

    position_std: float = 0.0
    velocity_std: float = 0.0
    seed: int = 0

    def validate(self, prefix: str = "errors.state_noise.") -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_nonnegative(f"{prefix}position_std", self.position_std)
        check_nonnegative(f"{prefix}velocity_std", self.velocity_std)
        if self.seed < 0:
            raise ConfigError(f"{prefix}seed={self.seed!r} must be an integer >= 0")

    @property
    def enabled(self) -> bool:
        """Some standard deviation is > 0."""
        return self.position_std > 0.0 or self.velocity_std > 0.0


@dataclass
class ModelErrorsConfig:
    """How the simulated robot and world differ from the controller's model.

    Attributes:
        mass_scale: [-] every link's mass (and rotational inertia) times this (> 0).
        torso_mass: [kg] added to the torso link (its mass stays > 0).
        torso_com_offset: [m] (3,) shift of the torso's centre of mass in its body frame.
        friction: [-] foot-floor Coulomb friction (None: the robot's ``friction``).
        floor_height: [m] height of the floor surface (the robot starts standing on it).
        floor_tilt: [deg] (2,) roll about +x and pitch about +y of the floor, about the
            world origin (each within ±15).
        controller_delay_steps: control periods the measured state lags (0–10).
        state_noise: Gaussian noise on the measured state.
    """

    mass_scale: float = 1.0
    torso_mass: float = 0.0
    torso_com_offset: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    friction: float | None = None
    floor_height: float = 0.0
    floor_tilt: list[float] = field(default_factory=lambda: [0.0, 0.0])
    controller_delay_steps: int = 0
    state_noise: StateNoiseConfig = field(default_factory=StateNoiseConfig)

    def validate(self, prefix: str = "errors.") -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        check_types(self, prefix)
        check_positive(f"{prefix}mass_scale", self.mass_scale)
        check_finite_number(f"{prefix}torso_mass", self.torso_mass)
        _check_vector(f"{prefix}torso_com_offset", self.torso_com_offset, 3)
        if self.friction is not None:
            check_positive(f"{prefix}friction", self.friction)
        check_finite_number(f"{prefix}floor_height", self.floor_height)
        _check_vector(f"{prefix}floor_tilt", self.floor_tilt, 2)
        for i, angle in enumerate(self.floor_tilt):
            if abs(angle) > MAX_FLOOR_TILT_DEG:
                raise ConfigError(f"{prefix}floor_tilt[{i}]={angle!r} deg must be within "
                                  f"±{MAX_FLOOR_TILT_DEG:g}")
        if not 0 <= self.controller_delay_steps <= MAX_CONTROLLER_DELAY_STEPS:
            raise ConfigError(f"{prefix}controller_delay_steps={self.controller_delay_steps!r}"
                              f" must be an integer in [0, {MAX_CONTROLLER_DELAY_STEPS}]")
        self.state_noise.validate(f"{prefix}state_noise.")

    @property
    def changes_inertia(self) -> bool:
        """Some link's mass or centre of mass differs from the model."""
        return (self.mass_scale != 1.0 or self.torso_mass != 0.0
                or any(v != 0.0 for v in self.torso_com_offset))

    @property
    def changes_floor(self) -> bool:
        """The floor's height, tilt or friction differs from the model."""
        return (self.friction is not None or self.floor_height != 0.0
                or any(v != 0.0 for v in self.floor_tilt))


def _check_vector(name: str, values: list, size: int) -> None:
    if len(values) != size:
        raise ConfigError(f"{name}={values!r} must have {size} entries")
    for i, value in enumerate(values):
        check_finite_number(f"{name}[{i}]", value)


def erroneous_inertia(mass: float, com, central_inertia, mass_scale: float = 1.0,
                      added_mass: float = 0.0, com_offset=(0.0, 0.0, 0.0)):
    """Mass [kg], CoM [m] and central rotational inertia [kg m²] of a link after the errors:
    ``m' = s m + Δm``, ``c' = c + Δc``, ``I' = (m'/m) I_c`` (the link's shape kept, its
    density scaled).

    Raises:
        ConfigError: ``m'`` is not > 0.
    """
    new_mass = mass_scale * mass + added_mass
    if not new_mass > 0.0:
        raise ConfigError(f"the link mass {mass:g} kg x {mass_scale:g} + {added_mass:g} kg "
                          "must stay > 0")
    scale = new_mass / mass
    return new_mass, np.asarray(com, float) + np.asarray(com_offset, float), \
        scale * np.asarray(central_inertia, float)


def apply_inertia_errors(plant, plant_context, instance, torso_body: str,
                         errors: ModelErrorsConfig) -> None:
    """Set the spatial inertias of ``instance``'s links in ``plant_context`` (parameters of
    the simulation, not the plant's defaults the controller side was built from):
    :func:`erroneous_inertia` with ``errors.mass_scale`` on every link with mass, and the
    torso's added mass and CoM offset on ``torso_body``.

    Raises:
        ConfigError: an unknown ``torso_body``, or a link mass that would not stay > 0.
    """
    from pydrake.multibody.tree import RotationalInertia, SpatialInertia

    if not errors.changes_inertia:
        return
    if not plant.HasBodyNamed(torso_body, instance):
        raise ConfigError(f"torso_body={torso_body!r} is not a body of the robot")
    torso = plant.GetBodyByName(torso_body, instance)
    for index in plant.GetBodyIndices(instance):
        body = plant.get_body(index)
        M = body.CalcSpatialInertiaInBodyFrame(plant_context)
        mass = M.get_mass()
        if mass <= 0.0:
            continue
        com = M.get_com()
        central = M.Shift(com).CalcRotationalInertia().CopyToFullMatrix3()
        is_torso = body.index() == torso.index()
        new_mass, new_com, new_central = erroneous_inertia(
            mass, com, central, errors.mass_scale,
            errors.torso_mass if is_torso else 0.0,
            errors.torso_com_offset if is_torso else (0.0, 0.0, 0.0))
        I = RotationalInertia(new_central[0, 0], new_central[1, 1], new_central[2, 2],
                              new_central[0, 1], new_central[0, 2], new_central[1, 2])
        body.SetSpatialInertiaInBodyFrame(
            plant_context, SpatialInertia.MakeFromCentralInertia(new_mass, new_com, I))


def floor_pose(errors: ModelErrorsConfig):
    """``X_WF`` of the floor surface frame: rotated by roll ``floor_tilt[0]`` and pitch
    ``floor_tilt[1]`` [deg] about the world origin, raised by ``floor_height`` [m]."""
    from pydrake.math import RigidTransform, RollPitchYaw

    roll, pitch = (math.radians(v) for v in errors.floor_tilt)
    return RigidTransform(RollPitchYaw(roll, pitch, 0.0), [0.0, 0.0, errors.floor_height])


def floor_height_at(errors: ModelErrorsConfig, xy) -> float:
    """[m] height of the erroneous floor surface above the world point ``xy``."""
    X_WF = floor_pose(errors)
    normal = X_WF.rotation().matrix()[:, 2]
    origin = X_WF.translation()
    x, y = float(xy[0]), float(xy[1])
    return float(origin[2] - (normal[0] * (x - origin[0]) + normal[1] * (y - origin[1]))
                 / normal[2])


def AddErroneousGround(plant, robot, errors: ModelErrorsConfig, size: float = 200.0):
    """Register the floor of ``errors`` on ``plant``'s world: a ``size`` x ``size`` x 1 m
    box whose top face is the surface of :func:`floor_pose`, its friction chosen so the
    foot-floor contact has ``errors.friction`` (default ``robot.friction``). Returns the
    collision GeometryId."""
    from pydrake.geometry import Box
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import CoulombFriction

    from loco_drake.robots.model import ROBOT_FRICTION, ground_friction_for

    friction = robot.friction if errors.friction is None else errors.friction
    mu = ground_friction_for(friction, ROBOT_FRICTION)
    box = Box(size, size, 1.0)
    X_WG = floor_pose(errors) @ RigidTransform([0.0, 0.0, -0.5])
    geometry_id = plant.RegisterCollisionGeometry(plant.world_body(), X_WG, box, "ground",
                                                  CoulombFriction(mu, mu))
    plant.RegisterVisualGeometry(plant.world_body(), X_WG, box, "ground_visual",
                                 np.array([0.75, 0.8, 0.75, 1.0]))
    return geometry_id


def lift_onto_floor(plant, plant_context, instance, pelvis_body: str,
                    errors: ModelErrorsConfig) -> None:
    """Raise the floating ``pelvis_body`` in ``plant_context`` by the floor's height under
    it, so the robot starts standing on the erroneous floor.

    Raises:
        ConfigError: the floor is not at z = 0 there and the pelvis is not a free body.
    """
    pelvis = plant.GetBodyByName(pelvis_body, instance)
    X_WP = plant.EvalBodyPoseInWorld(plant_context, pelvis)
    dz = floor_height_at(errors, X_WP.translation()[:2])
    if dz == 0.0:
        return
    if not pelvis.is_floating_base_body():
        raise ConfigError(f"errors.floor_height={errors.floor_height!r}: the robot's "
                          f"{pelvis_body!r} is not a free body that could be raised onto it")
    X_WP.set_translation(X_WP.translation() + [0.0, 0.0, dz])
    plant.SetFreeBodyPose(plant_context, pelvis, X_WP)


def state_noise_std(plant, instance, noise: StateNoiseConfig) -> np.ndarray:
    """(nq + nv,) standard deviations of :class:`StateNoiseConfig` on ``[q; v]`` of
    ``instance``: ``position_std`` on the positions but floating-base quaternions (0
    there), ``velocity_std`` on the velocities."""
    nq, nv = plant.num_positions(instance), plant.num_velocities(instance)
    position = np.full(nq, noise.position_std)
    for index in plant.GetBodyIndices(instance):
        body = plant.get_body(index)
        if body.is_floating_base_body() and body.has_quaternion_dofs():
            start = _instance_position_offset(plant, instance, body)
            position[start:start + 4] = 0.0
    return np.concatenate([position, np.full(nv, noise.velocity_std)])


def _instance_position_offset(plant, instance, body) -> int:
    """Index of ``body``'s first floating position within ``instance``'s positions."""
    selector = np.zeros(plant.num_positions())
    selector[body.floating_positions_start()] = 1.0
    return int(np.argmax(plant.GetPositionsFromArray(instance, selector)))


@dataclass
class MeasuredState:
    """The state the controller side reads: ``port``, the output of the optional
    ``delay`` (Drake's ``DiscreteTimeDelay``) and ``noise``
    (:class:`~loco_drake.systems.state_noise.AdditiveStateNoise`) after the plant."""

    port: object
    delay: object = None
    noise: object = None

    def initialize(self, plant, instance, root_context) -> None:
        """Fill the delay's buffer with the initial state in ``root_context`` (as if the
        robot had stood still before t = 0; Drake's default buffer is zeros)."""
        if self.delay is None:
            return
        x0 = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(root_context),
                                             instance)
        context = self.delay.GetMyMutableContextFromRoot(root_context)
        size = context.get_discrete_state_vector().size()
        context.SetDiscreteState(np.tile(x0, size // x0.size))


def AddMeasuredState(builder, plant, instance, errors: ModelErrorsConfig,
                     period: float) -> MeasuredState:
    """The state ``[q; v]`` the controller side reads: the plant's own state port, or after
    ``errors.controller_delay_steps`` periods of Drake's ``DiscreteTimeDelay`` and
    :class:`~loco_drake.systems.state_noise.AdditiveStateNoise` (``period`` [s]: the
    controller's). Call :meth:`MeasuredState.initialize` on the simulation's Context."""
    from pydrake.systems.primitives import DiscreteTimeDelay

    from loco_drake.systems.state_noise import AdditiveStateNoise

    measured = MeasuredState(plant.get_state_output_port(instance))
    size = plant.num_positions(instance) + plant.num_velocities(instance)
    if errors.controller_delay_steps > 0:
        measured.delay = builder.AddSystem(
            DiscreteTimeDelay(period, errors.controller_delay_steps, size))
        measured.delay.set_name("state_delay")
        builder.Connect(measured.port, measured.delay.get_input_port())
        measured.port = measured.delay.get_output_port()
    if errors.state_noise.enabled:
        measured.noise = builder.AddSystem(AdditiveStateNoise(
            state_noise_std(plant, instance, errors.state_noise), period,
            errors.state_noise.seed))
        measured.noise.set_name("state_noise")
        builder.Connect(measured.port, measured.noise.GetInputPort("state"))
        measured.port = measured.noise.GetOutputPort("measured_state")
    return measured


def apply_model_errors(built, errors: ModelErrorsConfig, root_context) -> None:
    """Before a run: the inertia errors and the start on the floor in the plant's Context
    of ``root_context``, then the measured state's delay buffer (``built`` holds
    ``plant``, ``robot_instance``, ``robot_config`` and ``measured_state``)."""
    plant, instance, robot = built.plant, built.robot_instance, built.robot_config
    plant_context = plant.GetMyMutableContextFromRoot(root_context)
    apply_inertia_errors(plant, plant_context, instance, robot.torso_body, errors)
    lift_onto_floor(plant, plant_context, instance, robot.pelvis_body, errors)
    built.measured_state.initialize(plant, instance, root_context)
