"""The per-tick inputs of the whole-body controller (chapter 4).

One :class:`ControllerInputs` carries everything a controller tick reads: the robot state,
which feet are in contact, the desired CoM force and the task references. It is passed as is
from the Drake system (:class:`~loco_drake.systems.whole_body_controller.WholeBodyController`)
to the kernel (:meth:`~loco_drake.wbc.controller.WholeBodyControl.compute`) or to its worker
process (:meth:`~loco_drake.wbc.pipeline.RemoteWholeBodyControl.submit`); the arrays are the
callers' own (no copy is made), validation happens in the kernel.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class ControllerInputs(NamedTuple):
    """Inputs of one whole-body controller tick.

    Attributes:
        q: plant positions (the controller model's order).
        v: plant velocities.
        contact: (2,) left/right foot in contact (truthy).
        com_force: (3,) desired external CoM force ``F_ext,des`` [N].
        foot_references: (2, 19) swing references, one row per foot, see
            :func:`~loco_drake.wbc.references.foot_reference` (ignored for stance feet; None:
            hold the current pose).
        torso_reference: (7,) ``[ζ wxyz; ω]`` (None: upright with the mean yaw of the feet).
        angular_momentum_reference: (3,) ``L_ref`` [kg m²/s] (None: 0).
    """

    q: np.ndarray
    v: np.ndarray
    contact: tuple | np.ndarray
    com_force: np.ndarray
    foot_references: np.ndarray | None = None
    torso_reference: np.ndarray | None = None
    angular_momentum_reference: np.ndarray | None = None
