"""Meshcat markers of the walking controller: CoM, DCM, VRP/eCMP, footholds, contact forces."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Box, Cylinder, Meshcat, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import LeafSystem

from loco_drake.tools.validation import check_positive

#: Meshcat path of all markers.
PREFIX = "/markers"
COLORS = {
    "com": Rgba(0.1, 0.7, 0.2, 1.0),
    "dcm": Rgba(0.1, 0.3, 0.9, 1.0),
    "vrp": Rgba(0.9, 0.6, 0.0, 1.0),
    "ecmp": Rgba(0.9, 0.1, 0.7, 1.0),
    "planned": Rgba(0.1, 0.1, 0.1, 0.8),
    "adjusted": Rgba(0.9, 0.1, 0.1, 0.9),
    "force": Rgba(0.95, 0.8, 0.1, 1.0),
}
#: Arrow length per newton [m/N].
FORCE_SCALE = 0.5 / 700.0


def _arrow_pose(origin: np.ndarray, vector: np.ndarray) -> tuple[RigidTransform, float]:
    """Pose of a unit cylinder (axis z, centred) drawn from ``origin`` along ``vector``."""
    length = float(np.linalg.norm(vector))
    if length < 1e-9:
        return RigidTransform(origin), 1e-6
    z = vector / length
    rotation = RotationMatrix.MakeFromOneVector(z, 2)
    return RigidTransform(rotation, origin + 0.5 * vector), length


def add_foot_force_arrows(meshcat: Meshcat, prefix: str) -> None:
    """Create the left/right contact-force arrows under ``prefix``."""
    for side in ("left", "right"):
        meshcat.SetObject(f"{prefix}/force/{side}", Cylinder(0.012, 1.0), COLORS["force"])


def draw_foot_force_arrows(meshcat: Meshcat, prefix: str, plant, scratch, instance, soles,
                           state, wrenches, t: float) -> None:
    """Place each foot's arrow at its sole (pose from ``state``), along its contact force
    (``wrenches`` ``[τ; F]`` (12), left then right), in the recording at time ``t``."""
    plant.SetPositionsAndVelocities(scratch, instance, state)
    for i, side in enumerate(("left", "right")):
        sole = soles[i].CalcPoseInWorld(scratch).translation()
        pose, length = _arrow_pose(sole, FORCE_SCALE * wrenches[6 * i + 3:6 * i + 6])
        meshcat.SetTransform(f"{prefix}/force/{side}", pose, t)
        meshcat.SetProperty(f"{prefix}/force/{side}", "scale", [1.0, 1.0, length], t)


class WalkingMarkers(LeafSystem):
    """Draws the controller's references into Meshcat (and its recording) while simulating.

    .. pydrake_system::

        name: WalkingMarkers
        input_ports:
        - plant_state
        - com_state
        - dcm
        - vrp_reference
        - footholds
        - foot_wrenches

    Spheres mark the CoM (green), the DCM (blue), the VRP (orange) and the eCMP
    ``r_vrp − Δz_vrp ẑ`` (magenta); black sole outlines the planned footholds, red spheres the
    adjusted ones; yellow arrows the contact forces of each foot at its sole (from the
    ``foot_wrenches`` ``[τ; F]`` (12) of the controller).  Publishes every ``period`` [s];
    keeps a scratch plant Context and the last drawn footholds (one Context only).
    """

    def __init__(self, meshcat: Meshcat, plant, robot_instance, robot_config, planned_footholds,
                 dz_vrp: float, period: float = 1.0 / 32.0, yaws=None):
        super().__init__()
        self._meshcat = meshcat
        self._plant = plant
        self._scratch = plant.CreateDefaultContext()
        self._soles = [plant.GetFrameByName(name, robot_instance)
                       for name in (robot_config.left_sole_frame, robot_config.right_sole_frame)]
        self._dz = check_positive("dz_vrp", dz_vrp)
        n = plant.num_positions(robot_instance) + plant.num_velocities(robot_instance)
        self._instance = robot_instance
        self._state_port = self.DeclareVectorInputPort("plant_state", n)
        self._com_port = self.DeclareVectorInputPort("com_state", 6)
        self._dcm_port = self.DeclareVectorInputPort("dcm", 3)
        self._vrp_port = self.DeclareVectorInputPort("vrp_reference", 3)
        planned = np.asarray(planned_footholds, dtype=float)
        self._footholds_port = self.DeclareAbstractInputPort(
            "footholds", AbstractValue.Make(planned))
        self._wrench_port = self.DeclareVectorInputPort("foot_wrenches", 12)
        self._drawn = np.full_like(planned, np.nan)
        self._setup(planned, np.zeros(len(planned)) if yaws is None else yaws)
        self.DeclarePeriodicPublishEvent(check_positive("period", period), 0.0, self._publish)

    def _setup(self, planned: np.ndarray, yaws) -> None:
        m = self._meshcat
        m.Delete(PREFIX)
        for name, radius in (("com", 0.05), ("dcm", 0.05), ("vrp", 0.04), ("ecmp", 0.04)):
            m.SetObject(f"{PREFIX}/{name}", Sphere(radius), COLORS[name])
        for k, p in enumerate(planned):
            m.SetObject(f"{PREFIX}/planned/{k}", Box(0.22, 0.10, 0.004), COLORS["planned"])
            m.SetTransform(f"{PREFIX}/planned/{k}", RigidTransform(
                RotationMatrix.MakeZRotation(float(yaws[k])), p + [0, 0, 0.002]))
            m.SetObject(f"{PREFIX}/adjusted/{k}", Sphere(0.03), COLORS["adjusted"])
        add_foot_force_arrows(m, PREFIX)

    def _publish(self, context) -> None:
        t = context.get_time()
        m = self._meshcat
        com = self._com_port.Eval(context)[:3]
        vrp = self._vrp_port.Eval(context)
        for name, p in (("com", com), ("dcm", self._dcm_port.Eval(context)), ("vrp", vrp),
                        ("ecmp", vrp - [0.0, 0.0, self._dz])):
            m.SetTransform(f"{PREFIX}/{name}", RigidTransform(p), t)
        footholds = np.asarray(self._footholds_port.Eval(context))
        changed = ~np.all(np.isclose(footholds, self._drawn), axis=1)
        for k in np.flatnonzero(changed):
            m.SetTransform(f"{PREFIX}/adjusted/{k}", RigidTransform(footholds[k]), t)
            self._drawn[k] = footholds[k]
        draw_foot_force_arrows(m, PREFIX, self._plant, self._scratch, self._instance,
                               self._soles, self._state_port.Eval(context),
                               self._wrench_port.Eval(context), t)
