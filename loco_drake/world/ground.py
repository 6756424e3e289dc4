"""Register a piecewise-flat :class:`~loco_drake.world.terrain.Terrain` in a plant."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Box
from pydrake.math import RigidTransform
from pydrake.multibody.plant import CoulombFriction

from loco_drake.robots.config import RobotConfig
from loco_drake.robots.model import ROBOT_FRICTION, AddGround, ground_friction_for

#: Colours of alternating terrain boxes (RGBA).
BOX_COLORS = (np.array([0.75, 0.8, 0.75, 1.0]), np.array([0.65, 0.72, 0.68, 1.0]))


def AddTerrain(plant, config: RobotConfig, terrain, x_range=(-3.0, 10.0), y_range=(-3.0, 3.0),
               robot_friction: float = ROBOT_FRICTION) -> list:
    """Add ``terrain`` to ``plant``'s world as collision + visual boxes; flat ground is
    :func:`~loco_drake.robots.model.AddGround`.  Friction as in ``AddGround`` (the combined
    coefficient equals ``config.friction``).  Returns the collision GeometryIds.
    """
    if terrain.kind == "flat" and terrain.params["z"] == 0.0:
        return [AddGround(plant, config, robot_friction)]
    mu = ground_friction_for(config.friction, robot_friction)
    ids = []
    for i, (center, size) in enumerate(terrain.boxes(x_range, y_range, thickness=0.5)):
        X_WB = RigidTransform(np.asarray(center, dtype=float))
        box = Box(*np.asarray(size, dtype=float))
        ids.append(plant.RegisterCollisionGeometry(plant.world_body(), X_WB, box,
                                                   f"terrain_{i}", CoulombFriction(mu, mu)))
        plant.RegisterVisualGeometry(plant.world_body(), X_WB, box, f"terrain_{i}_visual",
                                     BOX_COLORS[i % 2])
    return ids
