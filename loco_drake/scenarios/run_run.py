"""Run a whole-body running scenario: metrics, thesis-style plots, replay, signal log."""

from __future__ import annotations

import numpy as np


def sole_positions(built, state: np.ndarray) -> np.ndarray:
    """Sole-frame positions (T, 2, 3) [m] over a state log (T, n)."""
    plant, instance, robot = built.plant, built.robot_instance, built.robot_config
    context = plant.CreateDefaultContext()
    frames = [plant.GetFrameByName(f, instance) for f in robot.sole_frames]
    out = np.empty((len(state), 2, 3))
    for i, x in enumerate(state):
        plant.SetPositionsAndVelocities(context, instance, x)
        for k, frame in enumerate(frames):
            out[i, k] = frame.CalcPoseInWorld(context).translation()
    return out
