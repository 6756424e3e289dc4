"""Measured ground reaction force: the sum of the plant's contact forces on the robot."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import BasicVector, LeafSystem

#: Floating joints whose last three generalized velocities are ``v_WB`` in the world frame.
_FLOATING_JOINTS = ("quaternion_floating", "rpy_floating")


def base_force_index(plant, robot_instance) -> int | None:
    """Index, in ``robot_instance``'s generalized velocities, of the first of the three
    translational velocities ``v_WB`` (world frame) of its floating base; None if the
    instance has no floating base joint of that form.

    For such a tree the generalized force conjugate to ``v_WB`` is the sum of the world-frame
    forces on all of its bodies: every body point's velocity contains ``v_WB`` with an
    identity Jacobian, so ``J_vᵀ F`` sums the forces.
    """
    joints = [plant.get_joint(i) for i in plant.GetJointIndices(robot_instance)]
    velocities = sorted(v for j in joints
                        for v in range(j.velocity_start(), j.velocity_start() + j.num_velocities()))
    for joint in joints:
        if (joint.type_name() in _FLOATING_JOINTS
                and joint.parent_body().index() == plant.world_body().index()):
            return velocities.index(joint.velocity_start() + 3)
    return None


class ContactForceSum(LeafSystem):
    """Total contact force [N] (world frame) that the ground exerts on the robot.

    .. pydrake_system::

        name: ContactForceSum
        input_ports:
        - contact_results
        - generalized_contact_forces
        output_ports:
        - contact_force

    Plays the role of force sensors in the feet.  The observer (5.68–5.76) takes it as the
    known leg force, so impacts and the compliance of the contact model do not show up as
    perturbations.  With ``robot_instance`` (a free-floating robot) it reads the plant's
    ``generalized_contact_forces`` of that instance: the three entries conjugate to the
    floating base's translational velocity are the sum of the contact forces
    (:func:`base_force_index`), one port read instead of a Python loop over the contact
    pairs.  Otherwise it sums the point contacts of ``contact_results`` on every non-world
    body.  Only the port of the chosen way is declared.
    """

    def __init__(self, plant, robot_instance=None):
        super().__init__()
        self._world = plant.world_body().index()
        self._base_index = (None if robot_instance is None
                            else base_force_index(plant, robot_instance))
        if self._base_index is None:
            self._results_port = self.DeclareAbstractInputPort(
                "contact_results", AbstractValue.Make(ContactResults()))
            self.DeclareVectorOutputPort("contact_force", BasicVector(3), self._calc_from_pairs)
        else:
            self._forces_port = self.DeclareVectorInputPort(
                "generalized_contact_forces", plant.num_velocities(robot_instance))
            self.DeclareVectorOutputPort("contact_force", BasicVector(3), self._calc_from_base)

    @property
    def uses_generalized_forces(self) -> bool:
        """True if the force comes from the floating base's generalized contact force."""
        return self._base_index is not None

    def _calc_from_base(self, context, output):
        i = self._base_index
        output.SetFromVector(self._forces_port.Eval(context)[i:i + 3])

    def _calc_from_pairs(self, context, output):
        results = self._results_port.Eval(context)
        total = np.zeros(3)
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            force = info.contact_force()
            total += force if info.bodyB_index() != self._world else -force
        output.SetFromVector(total)


def AddContactForceSum(builder, plant, robot_instance=None) -> ContactForceSum:
    """Add a :class:`ContactForceSum` fed by ``plant`` (the generalized contact forces of
    ``robot_instance`` when it has a floating base, else the contact results)."""
    system = builder.AddSystem(ContactForceSum(plant, robot_instance))
    system.set_name("contact_force_sum")
    if system.uses_generalized_forces:
        builder.Connect(plant.get_generalized_contact_forces_output_port(robot_instance),
                        system.get_input_port())
    else:
        builder.Connect(plant.get_contact_results_output_port(), system.get_input_port())
    return system
