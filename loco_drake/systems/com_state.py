"""Centre-of-mass state of a robot in a MultibodyPlant."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from loco_drake.errors import ConfigError
from loco_drake.tools.com_kinematics import CenterOfMassKinematics


class CenterOfMassState(LeafSystem):
    """CoM position and velocity ``[x; ẋ]`` (6) [m, m/s] in world from ``[q; v]``.

    .. pydrake_system::

        name: CenterOfMassState
        input_ports:
        - plant_state
        output_ports:
        - com_state

    ``plant_state`` is the state of ``robot_instance`` (its ``get_state_output_port``).
    The output depends on that input only (not on the time), so Drake computes it once per
    plant state however many systems read it and at whichever event phase.

    The kinematics run compiled (:class:`~loco_drake.tools.com_kinematics.
    CenterOfMassKinematics`, the plant's default masses) when the instance's joints allow
    it; otherwise Drake computes them on a scratch plant Context kept on the system (one
    Context at a time).  ``uses_compiled_kinematics`` says which.
    """

    def __init__(self, plant, robot_instance):
        super().__init__()
        self._plant = plant
        self._instance = robot_instance
        try:
            self._kinematics = CenterOfMassKinematics(plant, robot_instance)
        except ConfigError:
            self._kinematics = None
        self._scratch = plant.CreateDefaultContext() if self._kinematics is None else None
        n = plant.num_positions(robot_instance) + plant.num_velocities(robot_instance)
        self._state_port = self.DeclareVectorInputPort("plant_state", n)
        self.DeclareVectorOutputPort(
            "com_state", BasicVector(6), self._calc,
            prerequisites_of_calc={self.input_port_ticket(self._state_port.get_index())})

    @property
    def uses_compiled_kinematics(self) -> bool:
        """True if the CoM state comes from the compiled kinematics, False: from Drake."""
        return self._kinematics is not None

    def _calc(self, context, output):
        if self._kinematics is not None:
            output.SetFromVector(self._kinematics.com_state(self._state_port.Eval(context)))
            return
        plant, ctx = self._plant, self._scratch
        plant.SetPositionsAndVelocities(ctx, self._instance, self._state_port.Eval(context))
        com = plant.CalcCenterOfMassPositionInWorld(ctx, [self._instance])
        vel = plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx, [self._instance])
        output.SetFromVector(np.concatenate([com, vel]))


def AddCenterOfMassState(builder, plant, robot_instance, state_port=None
                         ) -> CenterOfMassState:
    """Add a :class:`CenterOfMassState` fed by ``plant``'s state of ``robot_instance`` (or
    the measured ``state_port``)."""
    system = builder.AddSystem(CenterOfMassState(plant, robot_instance))
    system.set_name("com_state")
    state_port = plant.get_state_output_port(robot_instance) if state_port is None \
        else state_port
    builder.Connect(state_port, system.get_input_port())
    return system
