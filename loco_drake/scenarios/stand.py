"""Standing balance of the humanoid under the whole-body QP, with an optional torso push.

``MakeStandDiagram(scenario)`` wires a discrete ``MultibodyPlant`` (SAP, lagged contact)
with the humanoid on flat ground, a DCM regulator towards the initial CoM (the walking
tracker (5.63) with constant references), the :class:`WholeBodyController` and a torso
push through the plant's ``applied_spatial_force`` input.  ``run_stand`` (in
:mod:`loco_drake.scenarios.stand_run`) simulates it and writes the outputs.

No ``from __future__ import annotations``: ``yaml_load_typed`` reads the field types.
"""

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue, Value
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    ExternallyAppliedSpatialForce,
    MultibodyPlantConfig,
)
from pydrake.systems.framework import DiagramBuilder, LeafSystem, ValueProducer
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from loco_drake.errors import ConfigError
from loco_drake.robots.config import load_robot_config
from loco_drake.robots.model import AddGround, AddHumanoid, nominal_positions
from loco_drake.scenarios.output import load_scenario_yaml
from loco_drake.systems.perturbations import PUSH_DIRECTIONS
from loco_drake.systems.whole_body_controller import AddWholeBodyController
from loco_drake.tools.validation import check_choice, check_nonnegative, check_positive
from loco_drake.walking.tracking import desired_external_force_xyz
from loco_drake.wbc.config import WbcConfig


@dataclass
class StandScenario:
    """A standing-balance run.

    Attributes:
        name: Scenario name (metrics, output folder).
        robot: Bundled robot name or robot YAML path.
        duration: [s] simulated time.
        time_step: [s] plant step (discrete SAP).
        contact_approximation: Drake's discrete contact approximation (``"lagged"``,
            ``"similar"``, ...).
        controller_period: [s] whole-body QP period (1e-3 = 1 kHz).
        pipelined_controller: Compute the QP in a second process, overlapping the plant
            step (one period more actuation latency; see ``WholeBodyController``).
        k_xi: [1/s] DCM tracking gain of (5.61)-(5.63).
        push_force: [N] magnitude of the torso push (0: none).
        push_direction: ``"x"``, ``"y"``, ``"-x"`` or ``"-y"`` (world frame).
        push_duration: [s] push length.
        push_time: [s] push start.
        push_height: [m] point of the push above the torso frame origin.
        fall_height: [m] CoM height under which the robot counts as fallen.
        sim_joint_limits: The simulated plant enforces the URDF joint position limits
            (False only to verify the controller's own limit handling).
        log_period: [s] sampling period of the signal log.
        wbc: Whole-body QP parameters.
    """

    name: str = "stand"
    robot: str = "loco_humanoid"
    duration: float = 10.0
    time_step: float = 1e-3
    contact_approximation: str = "lagged"
    controller_period: float = 1e-3
    pipelined_controller: bool = False
    k_xi: float = 3.0
    push_force: float = 0.0
    push_direction: str = "x"
    push_duration: float = 0.1
    push_time: float = 1.0
    push_height: float = 0.25
    fall_height: float = 0.55
    sim_joint_limits: bool = True
    log_period: float = 0.005
    wbc: WbcConfig = field(default_factory=WbcConfig)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        for name in ("duration", "time_step", "controller_period", "k_xi", "push_duration",
                     "fall_height", "log_period"):
            check_positive(name, getattr(self, name))
        for name in ("push_force", "push_time"):
            check_nonnegative(name, getattr(self, name))
        if not math.isfinite(self.push_height):
            raise ConfigError(f"push_height={self.push_height!r} must be finite")
        check_choice("push_direction", self.push_direction, PUSH_DIRECTIONS)
        check_choice("contact_approximation", self.contact_approximation,
                     ("lagged", "similar", "sap", "tamsi"))
        self.wbc.validate()

    @property
    def push_vector(self) -> np.ndarray:
        """[N] the push force in world."""
        return self.push_force * np.asarray(PUSH_DIRECTIONS[self.push_direction])


def load_stand_scenario(path) -> StandScenario:
    """Load a :class:`StandScenario` from YAML (unknown keys are errors)."""
    return load_scenario_yaml(StandScenario, path)


class DcmStandingRegulator(LeafSystem):
    """Desired external CoM force keeping the DCM at a fixed reference (5.61)-(5.63).

    With constant references ``ξ_ref = r_vrp,ref = x_ref`` the tracker
    :func:`loco_drake.walking.tracking.desired_external_force` gives
    ``F = (m/b²)(x - x_ref - (1 + b k_ξ)(ξ - x_ref)) + m g ẑ``, ``b = sqrt(Δz/g)`` with
    ``Δz`` the reference CoM height above the ground.

    .. pydrake_system::

        name: DcmStandingRegulator
        input_ports:
        - plant_state
        output_ports:
        - com_force_desired
        - com_dcm

    ``com_dcm`` is ``[x; ẋ; ξ]`` (9).  Both outputs come from one cache entry that depends
    on ``plant_state`` only, so the CoM kinematics run once per plant state.  Keeps a
    scratch plant Context: one Context only.
    """

    def __init__(self, plant, robot_instance, com_reference, k_xi: float) -> None:
        super().__init__()
        self._plant = plant
        self._instance = robot_instance
        self._instances = [robot_instance]
        self._scratch = plant.CreateDefaultContext()
        self.com_reference = np.array(com_reference, dtype=float)
        self.gravity = float(-plant.gravity_field().gravity_vector()[2])
        self.b = math.sqrt(self.com_reference[2] / self.gravity)
        self.k_xi = check_positive("k_xi", k_xi)
        self.mass = plant.CalcTotalMass(self._scratch, [robot_instance])
        self._reference = self.com_reference.tolist()
        n = plant.num_positions(robot_instance) + plant.num_velocities(robot_instance)
        self._state_port = self.DeclareVectorInputPort("plant_state", n)
        self._com_dcm_cache = self.DeclareCacheEntry(
            "com_dcm", ValueProducer(allocate=lambda: AbstractValue.Make([0.0] * 9),
                                     calc=self._calc_com_dcm_cache),
            prerequisites_of_calc={self.input_port_ticket(self._state_port.get_index())})
        cache = {self._com_dcm_cache.ticket()}
        self.DeclareVectorOutputPort("com_force_desired", 3, self._calc_force,
                                     prerequisites_of_calc=cache)
        self.DeclareVectorOutputPort("com_dcm", 9, self._calc_com_dcm,
                                     prerequisites_of_calc=cache)

    def _calc_com_dcm_cache(self, context, value) -> None:
        """``[x; ẋ; ξ]`` as 9 floats, ``ξ = x + b ẋ`` (5.20)."""
        plant, ctx = self._plant, self._scratch
        plant.SetPositionsAndVelocities(ctx, self._instance, self._state_port.Eval(context))
        com = plant.CalcCenterOfMassPositionInWorld(ctx, self._instances).tolist()
        vel = plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx, self._instances).tolist()
        b = self.b
        value.set_value(com + vel + [com[i] + b * vel[i] for i in range(3)])

    def _calc_force(self, context, output) -> None:
        x = self._com_dcm_cache.Eval(context)
        ref = self._reference
        output.SetFromVector(desired_external_force_xyz(
            x[:3], x[6:], ref, ref, self.b, self.k_xi, self.mass, self.gravity))

    def _calc_com_dcm(self, context, output) -> None:
        output.SetFromVector(self._com_dcm_cache.Eval(context))


class TorsoPush(LeafSystem):
    """A constant world-frame force on a body during ``[start, start + duration)``.

    .. pydrake_system::

        name: TorsoPush
        output_ports:
        - applied_spatial_force
        - push_force

    ``applied_spatial_force`` feeds the plant's input of the same name; ``push_force``
    (3) [N] is the applied force for logging.
    """

    def __init__(self, body, force, start: float, duration: float, point=(0.0, 0.0, 0.0)):
        super().__init__()
        self._body_index = body.index()
        self._force = np.asarray(force, dtype=float)
        self._start = float(start)
        self._end = float(start) + float(duration)
        self._point = np.asarray(point, dtype=float)
        push = ExternallyAppliedSpatialForce()
        push.body_index = self._body_index
        push.p_BoBq_B = self._point
        push.F_Bq_W = SpatialForce(np.zeros(3), self._force)
        self._active, self._idle = [push], []  # the two possible outputs, built once
        self.DeclareAbstractOutputPort(
            "applied_spatial_force", lambda: Value([ExternallyAppliedSpatialForce()]),
            self._calc_spatial)
        self.DeclareVectorOutputPort("push_force", 3, self._calc_force)

    def force_at(self, t: float) -> np.ndarray:
        """[N] the push at time ``t`` [s]."""
        return self._force if self._start <= t < self._end else np.zeros(3)

    def _calc_spatial(self, context, output) -> None:
        t = context.get_time()
        output.set_value(self._active if self._start <= t < self._end else self._idle)

    def _calc_force(self, context, output) -> None:
        output.SetFromVector(self.force_at(context.get_time()))


@dataclass
class StandDiagram:
    """The built standing diagram and handles to its parts."""

    diagram: object
    plant: object
    scene_graph: object
    robot_instance: object
    robot_config: object
    controller: object
    regulator: object
    push: object
    logs: dict
    visualizer: object
    q0: np.ndarray
    com_reference: np.ndarray


def MakeStandDiagram(scenario: StandScenario, meshcat=None) -> StandDiagram:
    """Build the standing diagram of ``scenario`` (Meshcat recording when given)."""
    scenario.validate()
    robot = load_robot_config(scenario.robot)
    builder = DiagramBuilder()
    plant_config = MultibodyPlantConfig(
        time_step=scenario.time_step,
        discrete_contact_approximation=scenario.contact_approximation)
    plant, scene_graph = AddMultibodyPlant(plant_config, builder)
    instance = AddHumanoid(plant, robot)
    AddGround(plant, robot)
    if not scenario.sim_joint_limits:
        for index in plant.GetJointIndices(instance):
            joint = plant.get_joint(index)
            if joint.num_positions() == 1:
                joint.set_position_limits([-np.inf], [np.inf])
    plant.Finalize()
    q0 = nominal_positions(plant, robot, instance)
    plant.SetDefaultPositions(instance, q0)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, instance, q0)
    com_reference = plant.CalcCenterOfMassPositionInWorld(context, [instance])
    controller = AddWholeBodyController(builder, plant, instance, robot, scenario.wbc,
                                        scenario.controller_period,
                                        scenario.pipelined_controller)
    regulator = builder.AddSystem(DcmStandingRegulator(plant, instance, com_reference,
                                                       scenario.k_xi))
    regulator.set_name("dcm_regulator")
    builder.Connect(plant.get_state_output_port(instance), regulator.get_input_port())
    builder.Connect(regulator.GetOutputPort("com_force_desired"),
                    controller.GetInputPort("com_force_desired"))
    contact = builder.AddSystem(ConstantVectorSource(np.ones(2)))
    contact.set_name("contact_state")
    builder.Connect(contact.get_output_port(), controller.GetInputPort("contact_state"))
    torso = plant.GetBodyByName(robot.torso_body, instance)
    push = builder.AddSystem(TorsoPush(torso, scenario.push_vector, scenario.push_time,
                                       scenario.push_duration, (0.0, 0.0, scenario.push_height)))
    push.set_name("torso_push")
    builder.Connect(push.GetOutputPort("applied_spatial_force"),
                    plant.get_applied_spatial_force_input_port())
    visualizer = None
    if meshcat is not None:
        from loco_drake.scenarios.replay import AddReplayVisualizer, set_replay_camera

        visualizer = AddReplayVisualizer(builder, scene_graph, meshcat)
        set_replay_camera(meshcat, com_reference)
    period = scenario.log_period
    logs = {
        "state": LogVectorOutput(plant.get_state_output_port(instance), builder, period),
        "com_dcm": LogVectorOutput(regulator.GetOutputPort("com_dcm"), builder, period),
        "force_desired": LogVectorOutput(regulator.GetOutputPort("com_force_desired"),
                                         builder, period),
        "foot_wrenches": LogVectorOutput(controller.GetOutputPort("foot_wrenches"), builder,
                                         period),
        "actuation": LogVectorOutput(controller.GetOutputPort("actuation"), builder, period),
        "qp_diagnostics": LogVectorOutput(controller.GetOutputPort("qp_diagnostics"), builder,
                                          period),
        "push": LogVectorOutput(push.GetOutputPort("push_force"), builder, period),
    }
    diagram = builder.Build()
    diagram.set_name("stand")
    return StandDiagram(diagram, plant, scene_graph, instance, robot, controller, regulator,
                        push, logs, visualizer, q0, com_reference)


def stand_diagram():
    """The standing Diagram with default settings (for ``loco-drake diagram stand``)."""
    return MakeStandDiagram(StandScenario()).diagram
