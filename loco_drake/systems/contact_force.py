"""Measured ground reaction force: the sum of the plant's contact forces on the robot."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import BasicVector, LeafSystem


class ContactForceSum(LeafSystem):
    """Total contact force [N] (world frame) that the ground exerts on the robot.

    .. pydrake_system::

        name: ContactForceSum
        input_ports:
        - contact_results
        output_ports:
        - contact_force

    Plays the role of force sensors in the feet: it reads the plant's ``contact_results``
    (point contacts) and sums the force on every non-world body.  The observer (5.68–5.76)
    takes it as the known leg force, so impacts and the compliance of the contact model do
    not show up as perturbations.
    """

    def __init__(self, plant):
        super().__init__()
        self._world = plant.world_body().index()
        self._results_port = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        self.DeclareVectorOutputPort("contact_force", BasicVector(3), self._calc)

    def _calc(self, context, output):
        results = self._results_port.Eval(context)
        total = np.zeros(3)
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            force = info.contact_force()
            total += force if info.bodyB_index() != self._world else -force
        output.SetFromVector(total)


def AddContactForceSum(builder, plant) -> ContactForceSum:
    """Add a :class:`ContactForceSum` fed by ``plant``'s contact results."""
    system = builder.AddSystem(ContactForceSum(plant))
    system.set_name("contact_force_sum")
    builder.Connect(plant.get_contact_results_output_port(), system.get_input_port())
    return system
