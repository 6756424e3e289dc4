"""Reference inputs of the whole-body controller: layout, packing and validation.

Per foot (``foot_references``, 19 numbers, for the sole frame, world frame):
``[p (3) [m], ζ (4) wxyz, v (3) [m/s], ω (3) [rad/s], a (3) [m/s²], ω̇ (3) [rad/s²]]``.
Torso reference (7): ``[ζ (4) wxyz, ω (3) [rad/s]]``.
"""

from __future__ import annotations

import math

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array

FOOT_REFERENCE_SIZE = 19
TORSO_REFERENCE_SIZE = 7
_ZERO3 = (0.0, 0.0, 0.0)


def foot_reference(position, quaternion=(1.0, 0.0, 0.0, 0.0), velocity=(0.0, 0.0, 0.0),
                   angular_velocity=(0.0, 0.0, 0.0), acceleration=(0.0, 0.0, 0.0),
                   angular_acceleration=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Pack one foot's swing reference (19,) in the order documented in the module."""
    parts = [("position", position, 3), ("quaternion", quaternion, 4), ("velocity", velocity, 3),
             ("angular_velocity", angular_velocity, 3), ("acceleration", acceleration, 3),
             ("angular_acceleration", angular_acceleration, 3)]
    return np.concatenate([as_finite_array(n, v, (k,)) for n, v, k in parts])


def check_references(com_force, foot_references, torso_reference, angular_momentum):
    """Validate one tick's references; return them as arrays (torso quaternion normalised).

    Raises:
        ConfigError: a NaN/inf or wrongly shaped reference, naming its port.
    """
    force = np.asarray(com_force, dtype=float)
    if force.shape != (3,) or not np.isfinite(force).all():
        force = as_finite_array("com_force_desired", com_force, (3,))
    if foot_references is not None:
        foot_references = as_finite_array("foot_references", foot_references,
                                          (2, FOOT_REFERENCE_SIZE))
    if torso_reference is not None:
        torso_reference = as_finite_array("torso_reference", torso_reference,
                                          (TORSO_REFERENCE_SIZE,))
        w, x, y, z = torso_reference[:4].tolist()
        norm = math.sqrt(w * w + x * x + y * y + z * z)
        if not norm > 1e-9:
            raise ConfigError(f"torso_reference quaternion={torso_reference[:4].tolist()!r} "
                              "has zero norm")
        torso_reference = torso_reference.copy()
        torso_reference[:4] /= norm
    if angular_momentum is None:
        angular_momentum = _ZERO3
    else:
        angular_momentum = as_finite_array("angular_momentum_reference", angular_momentum, (3,))
    return force, foot_references, torso_reference, angular_momentum
