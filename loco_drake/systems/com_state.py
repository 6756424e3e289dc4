"""Centre-of-mass state of a robot in a MultibodyPlant."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem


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
    Keeps a scratch plant Context on the system: supports one Context at a time.
    """

    def __init__(self, plant, robot_instance):
        super().__init__()
        self._plant = plant
        self._instance = robot_instance
        self._scratch = plant.CreateDefaultContext()
        n = plant.num_positions(robot_instance) + plant.num_velocities(robot_instance)
        self._state_port = self.DeclareVectorInputPort("plant_state", n)
        self.DeclareVectorOutputPort(
            "com_state", BasicVector(6), self._calc,
            prerequisites_of_calc={self.input_port_ticket(self._state_port.get_index())})

    def _calc(self, context, output):
        plant, ctx = self._plant, self._scratch
        plant.SetPositionsAndVelocities(ctx, self._instance, self._state_port.Eval(context))
        com = plant.CalcCenterOfMassPositionInWorld(ctx, [self._instance])
        vel = plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx, [self._instance])
        output.SetFromVector(np.concatenate([com, vel]))


def AddCenterOfMassState(builder, plant, robot_instance) -> CenterOfMassState:
    """Add a :class:`CenterOfMassState` fed by ``plant``'s state of ``robot_instance``."""
    system = builder.AddSystem(CenterOfMassState(plant, robot_instance))
    system.set_name("com_state")
    builder.Connect(plant.get_state_output_port(robot_instance), system.get_input_port())
    return system
