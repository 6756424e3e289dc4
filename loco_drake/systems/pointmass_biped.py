"""Point mass with two massless point feet: the reduced plant of §5.4.1 and §6.8.1.

The robot is a single mass ``m`` at the CoM ``x`` [m]; each foot is a point that, while in
stance, can only push the CoM away from itself along the leg (6.46): with
``u_i = (x - p_i) / ||x - p_i||`` the unit vector from foot ``i`` to the CoM, the leg force
acting on the CoM is

    F_i = max(0, u_iᵀ F_des,i) u_i,

and zero when the foot is in swing or the leg is longer than ``leg_length_max``. The CoM obeys

    ẍ = (F_left + F_right + F_ext) / m + [0, 0, -g].

Pushes that cause a sudden velocity change (the 1 m/s pushes of Figs. 5.9/5.11) enter through
the ``velocity_change`` input as a cumulative amount; the plant remembers how much it has
applied and adds any new difference to ``ẋ`` as an instantaneous jump at its next periodic
check.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from loco_drake.tools.validation import as_finite_array, check_nonnegative, check_positive

_STATE_SIZE = 6


@dataclass
class PointMassBipedParams:
    """Parameters of the point-mass biped.

    Attributes:
        mass: CoM mass [kg] (60 kg for walking §5.4.1, 50 kg for running §6.8.1).
        gravity: magnitude of gravity [m/s²], acting along -z.
        leg_length_max: leg length [m] beyond which a leg produces no force.
        push_check_period: period [s] at which the ``velocity_change`` input is checked.
    """

    mass: float = 60.0  # [kg]
    gravity: float = 9.81  # [m/s^2]
    leg_length_max: float = 1.5  # [m]
    push_check_period: float = 1e-3  # [s]

    def __post_init__(self) -> None:
        self.mass = check_positive("mass", self.mass)
        self.gravity = check_nonnegative("gravity", self.gravity)
        self.leg_length_max = check_positive("leg_length_max", self.leg_length_max)
        self.push_check_period = check_positive("push_check_period", self.push_check_period)

    @property
    def weight(self) -> float:
        """Weight ``m g`` [N]."""
        return self.mass * self.gravity


def point_foot_leg_forces(
    com: np.ndarray,
    feet: np.ndarray,
    contact: np.ndarray,
    force_desired: np.ndarray,
    leg_length_max: float,
) -> np.ndarray:
    """Forces [N] that two point-foot legs can actually exert on the CoM (6.46), (5.87).

    Args:
        com: CoM position ``x`` [m], shape (3,).
        feet: foot positions [m], shape (2, 3) (left, right).
        contact: stance flags, shape (2,); a foot is in stance when its flag is > 0.5.
        force_desired: desired force [N] of each leg on the CoM, shape (2, 3).
        leg_length_max: leg length [m] beyond which a leg gives no force.

    Returns:
        Actual leg forces [N] on the CoM, shape (2, 3): the desired force projected onto the
        foot-to-CoM direction, clipped to pushing only.
    """
    forces = np.zeros((2, 3))
    for i in range(2):  # two legs: plain scalar code is faster than vectorised numpy here
        if contact[i] <= 0.5:
            continue
        leg = com - feet[i]  # foot -> CoM
        length = math.sqrt(leg @ leg)
        if length > leg_length_max or length < 1e-9:
            continue
        unit = leg / length
        push = unit @ force_desired[i]
        if push > 0.0:
            forces[i] = push * unit
    return forces


class PointMassBiped(LeafSystem):
    """Point mass with two massless point feet (§5.4.1, §6.8.1, (6.46)).

    .. pydrake_system::

        name: PointMassBiped
        input_ports:
        - foot_positions
        - contact
        - leg_force_desired
        - external_force (optional)
        - velocity_change (optional)
        output_ports:
        - state
        - leg_forces
        - com_acceleration

    Continuous state ``[x(3), ẋ(3)]``: CoM position [m] and velocity [m/s] in the world frame.
    Discrete state: the cumulative velocity change [m/s] already applied.

    Inputs: ``foot_positions`` (6: left xyz, right xyz [m]); ``contact`` (2: 1.0 for a foot in
    stance); ``leg_force_desired`` (6: force [N] each leg is asked to exert on the CoM);
    ``external_force`` (3 [N], unknown perturbation; zero when not connected);
    ``velocity_change`` (3 [m/s], cumulative velocity change of all pushes so far; zero when
    not connected).

    Outputs: ``state`` (6, no direct feedthrough); ``leg_forces`` (6, actual forces [N]);
    ``com_acceleration`` (3 [m/s²]).
    """

    def __init__(
        self,
        params: PointMassBipedParams | None = None,
        initial_state: np.ndarray | None = None,
    ) -> None:
        super().__init__()
        self._params = params if params is not None else PointMassBipedParams()
        x0 = np.zeros(_STATE_SIZE)
        if initial_state is not None:
            x0 = as_finite_array("initial_state", initial_state, (_STATE_SIZE,))
        self._gravity_vector = np.array([0.0, 0.0, -self._params.gravity])

        self._state_index = self.DeclareContinuousState(BasicVector(x0), 3, 3, 0)
        self._applied_index = self.DeclareDiscreteState(3)

        self._feet_port = self.DeclareVectorInputPort("foot_positions", 6)
        self._contact_port = self.DeclareVectorInputPort("contact", 2)
        self._force_desired_port = self.DeclareVectorInputPort("leg_force_desired", 6)
        self._external_force_port = self.DeclareVectorInputPort("external_force", 3)
        self._velocity_change_port = self.DeclareVectorInputPort("velocity_change", 3)

        self.DeclareVectorOutputPort(
            "state", _STATE_SIZE, self._CalcState, prerequisites_of_calc={self.xc_ticket()}
        )
        self.DeclareVectorOutputPort("leg_forces", 6, self._CalcLegForces)
        self.DeclareVectorOutputPort("com_acceleration", 3, self._CalcComAcceleration)

        self.DeclarePeriodicUnrestrictedUpdateEvent(
            self._params.push_check_period, 0.0, self._ApplyVelocityChange
        )

    @property
    def params(self) -> PointMassBipedParams:
        """The plant parameters."""
        return self._params

    def SetInitialState(self, context, x, xd) -> None:
        """Set CoM position ``x`` [m] and velocity ``xd`` [m/s] in this system's context.

        Also resets the applied velocity change to zero.
        """
        x = as_finite_array("x", x, (3,))
        xd = as_finite_array("xd", xd, (3,))
        context.SetContinuousState(np.concatenate([x, xd]))
        context.SetDiscreteState(self._applied_index, np.zeros(3))

    def _leg_forces(self, context) -> np.ndarray:
        xc = context.get_continuous_state_vector().CopyToVector()
        feet = self._feet_port.Eval(context).reshape(2, 3)
        contact = self._contact_port.Eval(context)
        force_desired = self._force_desired_port.Eval(context).reshape(2, 3)
        return point_foot_leg_forces(
            xc[:3], feet, contact, force_desired, self._params.leg_length_max
        )

    def _acceleration(self, context, leg_forces: np.ndarray) -> np.ndarray:
        total = leg_forces.sum(axis=0)
        if self._external_force_port.HasValue(context):
            total = total + self._external_force_port.Eval(context)
        return total / self._params.mass + self._gravity_vector

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        xc = context.get_continuous_state_vector().CopyToVector()
        acc = self._acceleration(context, self._leg_forces(context))
        derivatives.get_mutable_vector().SetFromVector(np.concatenate([xc[3:], acc]))

    def _CalcState(self, context, output) -> None:
        output.SetFromVector(context.get_continuous_state_vector().CopyToVector())

    def _CalcLegForces(self, context, output) -> None:
        output.SetFromVector(self._leg_forces(context).reshape(6))

    def _CalcComAcceleration(self, context, output) -> None:
        output.SetFromVector(self._acceleration(context, self._leg_forces(context)))

    def _ApplyVelocityChange(self, context, state) -> EventStatus:
        if not self._velocity_change_port.HasValue(context):
            return EventStatus.DidNothing()
        target = self._velocity_change_port.Eval(context)
        applied = context.get_discrete_state(self._applied_index).get_value()
        jump = target - applied
        if not np.any(jump):
            return EventStatus.DidNothing()
        xc = context.get_continuous_state_vector().CopyToVector()
        xc[3:] += jump
        state.get_mutable_continuous_state().SetFromVector(xc)
        state.get_mutable_discrete_state(self._applied_index).SetFromVector(target)
        return EventStatus.Succeeded()


def AddPointMassBiped(
    builder,
    params: PointMassBipedParams | None = None,
    initial_state: np.ndarray | None = None,
    name: str = "pointmass_biped",
) -> PointMassBiped:
    """Add a :class:`PointMassBiped` to ``builder`` and return it.

    Args:
        builder: a ``DiagramBuilder``.
        params: plant parameters (defaults if None).
        initial_state: default ``[x(3), ẋ(3)]`` [m, m/s] (zeros if None).
        name: system name in the diagram.
    """
    plant = builder.AddSystem(PointMassBiped(params, initial_state))
    plant.set_name(name)
    return plant
