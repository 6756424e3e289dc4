"""Meshcat markers of whole-body running: CoM, the two BID aim points, contact forces."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Cylinder, Meshcat, Rgba, Sphere
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from loco_drake.systems.walking_markers import add_foot_force_arrows, draw_foot_force_arrows
from loco_drake.tools.validation import check_positive

#: Meshcat path of all markers.
PREFIX = "/running_markers"
COLORS = {
    "com": Rgba(0.1, 0.7, 0.2, 1.0),
    "aim0": Rgba(0.9, 0.1, 0.1, 0.9),
    "aim1": Rgba(0.9, 0.5, 0.1, 0.9),
    "force": Rgba(0.95, 0.8, 0.1, 1.0),
}


class RunningMarkers(LeafSystem):
    """Draws the running controller's references into Meshcat (and its recording).

    .. pydrake_system::

        name: RunningMarkers
        input_ports:
        - plant_state
        - com_state
        - aim_points
        - foot_wrenches

    A green sphere marks the CoM, a red disc the first BID aim point (the next touch-down),
    an orange disc the second; yellow arrows the QP contact force of each foot at its sole.
    Publishes every ``period`` [s]; keeps a scratch plant Context (one Context only).
    """

    def __init__(self, meshcat: Meshcat, plant, robot_instance, robot_config,
                 period: float = 1.0 / 32.0):
        super().__init__()
        self._meshcat = meshcat
        self._plant = plant
        self._instance = robot_instance
        self._scratch = plant.CreateDefaultContext()
        self._soles = [plant.GetFrameByName(name, robot_instance)
                       for name in robot_config.sole_frames]
        n = plant.num_positions(robot_instance) + plant.num_velocities(robot_instance)
        self._state_port = self.DeclareVectorInputPort("plant_state", n)
        self._com_port = self.DeclareVectorInputPort("com_state", 6)
        self._aim_port = self.DeclareVectorInputPort("aim_points", 6)
        self._wrench_port = self.DeclareVectorInputPort("foot_wrenches", 12)
        m = meshcat
        m.Delete(PREFIX)
        m.SetObject(f"{PREFIX}/com", Sphere(0.04), COLORS["com"])
        for k in range(2):
            m.SetObject(f"{PREFIX}/aim{k}", Cylinder(0.04, 0.006), COLORS[f"aim{k}"])
        add_foot_force_arrows(m, PREFIX)
        self.DeclarePeriodicPublishEvent(check_positive("period", period), 0.0, self._publish)

    def _publish(self, context) -> None:
        t = context.get_time()
        m = self._meshcat
        m.SetTransform(f"{PREFIX}/com", RigidTransform(self._com_port.Eval(context)[:3]), t)
        aims = np.reshape(self._aim_port.Eval(context), (2, 3))
        for k in range(2):
            m.SetTransform(f"{PREFIX}/aim{k}", RigidTransform(aims[k] + [0.0, 0.0, 0.003]), t)
        draw_foot_force_arrows(m, PREFIX, self._plant, self._scratch, self._instance,
                               self._soles, self._state_port.Eval(context),
                               self._wrench_port.Eval(context), t)
