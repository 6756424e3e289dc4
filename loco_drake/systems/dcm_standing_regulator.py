"""DCM regulation of a standing robot: the walking tracker (5.61)-(5.63) with constant
references, as a LeafSystem."""

import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from loco_drake.errors import ConfigError
from loco_drake.tools.com_kinematics import CenterOfMassKinematics
from loco_drake.tools.validation import check_positive
from loco_drake.walking.tracking import desired_external_force_xyz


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

    ``com_dcm`` is ``[x; ẋ; ξ]`` (9).  Both outputs depend on ``plant_state`` only, and
    each computes the CoM state itself: the controller reads ``com_force_desired`` every
    tick and the log reads ``com_dcm`` at its own, lower rate, so a cache entry shared by
    the two would cost every tick more than the second CoM evaluation it saves at a log
    sample.  The kinematics run compiled
    (:class:`~loco_drake.tools.com_kinematics.CenterOfMassKinematics`, the plant's default
    masses) where the instance's joints allow it, otherwise on a scratch plant Context kept
    on the system (one Context at a time).
    """

    def __init__(self, plant, robot_instance, com_reference, k_xi: float) -> None:
        super().__init__()
        self._plant = plant
        self._instance = robot_instance
        self._instances = [robot_instance]
        self._scratch = plant.CreateDefaultContext()
        try:
            self._kinematics = CenterOfMassKinematics(plant, robot_instance)
        except ConfigError:
            self._kinematics = None
        self.com_reference = np.array(com_reference, dtype=float)
        self.gravity = float(-plant.gravity_field().gravity_vector()[2])
        self.b = math.sqrt(self.com_reference[2] / self.gravity)
        self.k_xi = check_positive("k_xi", k_xi)
        self.mass = plant.CalcTotalMass(self._scratch, [robot_instance])
        self._reference = self.com_reference.tolist()
        n = plant.num_positions(robot_instance) + plant.num_velocities(robot_instance)
        self._state_port = self.DeclareVectorInputPort("plant_state", n)
        state = {self.input_port_ticket(self._state_port.get_index())}
        self.DeclareVectorOutputPort("com_force_desired", 3, self._calc_force,
                                     prerequisites_of_calc=state)
        self.DeclareVectorOutputPort("com_dcm", 9, self._calc_com_dcm,
                                     prerequisites_of_calc=state)

    def _com_dcm(self, context) -> list:
        """``[x; ẋ; ξ]`` (9 floats) [m, m/s, m] at ``context``'s plant state, ``ξ = x + b ẋ``
        (5.20)."""
        if self._kinematics is not None:
            s = self._kinematics.com_state(self._state_port.Eval(context)).tolist()
        else:
            plant, ctx = self._plant, self._scratch
            plant.SetPositionsAndVelocities(ctx, self._instance, self._state_port.Eval(context))
            s = (plant.CalcCenterOfMassPositionInWorld(ctx, self._instances).tolist()
                 + plant.CalcCenterOfMassTranslationalVelocityInWorld(
                     ctx, self._instances).tolist())
        b = self.b
        return s + [s[0] + b * s[3], s[1] + b * s[4], s[2] + b * s[5]]

    def _calc_force(self, context, output) -> None:
        s, ref = self._com_dcm(context), self._reference
        output.SetFromVector(desired_external_force_xyz(
            s[:3], s[6:], ref, ref, self.b, self.k_xi, self.mass, self.gravity))

    def _calc_com_dcm(self, context, output) -> None:
        output.SetFromVector(self._com_dcm(context))
