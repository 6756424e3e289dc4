"""Scheduled perturbations: constant forces over intervals and sudden velocity changes."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array

#: Named push directions of the command line and scenarios (world frame, unit vectors).
PUSH_DIRECTIONS = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "-x": (-1.0, 0.0, 0.0),
                   "-y": (0.0, -1.0, 0.0)}


@dataclass
class ForceInterval:
    """A force [N] (world frame) acting from ``start`` to ``end`` [s], optionally ramped.

    With ``ramp=True`` the force grows linearly from zero at ``start`` to ``force`` at ``end``
    and stays there afterwards (the leaning scenario of Fig. 5.16).
    """

    start: float
    end: float
    force: list = field(default_factory=lambda: [0.0, 0.0, 0.0])
    ramp: bool = False

    def __post_init__(self):
        as_finite_array("force", self.force, (3,))
        if not (np.isfinite(self.start) and np.isfinite(self.end)) or self.end <= self.start:
            raise ConfigError(f"force interval end={self.end!r} must be > start={self.start!r}")

    def factor(self, t: float) -> float:
        """Share of ``force`` acting at time ``t`` [s]: 0 or 1, or the ramp's 0 → 1."""
        if self.ramp:
            return 0.0 if t < self.start else min(1.0, (t - self.start) / (self.end - self.start))
        return 1.0 if self.start <= t < self.end else 0.0

    def value(self, t: float) -> np.ndarray:
        """Force at time ``t`` [N]."""
        return np.asarray(self.force, dtype=float) * self.factor(t)


@dataclass
class VelocityPush:
    """A sudden change ``delta_v`` [m/s] of the CoM velocity at ``time`` [s]."""

    time: float
    delta_v: list = field(default_factory=lambda: [0.0, 0.0, 0.0])

    def __post_init__(self):
        as_finite_array("delta_v", self.delta_v, (3,))
        as_finite_array("time", self.time, ())


class PerturbationSchedule(LeafSystem):
    """Outputs the scheduled perturbation force and the cumulative velocity change.

    .. pydrake_system::

        name: PerturbationSchedule
        output_ports:
        - external_force
        - velocity_change

    ``external_force`` [N] is the sum of the active :class:`ForceInterval` s;
    ``velocity_change`` [m/s] the sum of the :class:`VelocityPush` es whose time has come.
    """

    def __init__(self, forces=(), pushes=()):
        super().__init__()
        self._forces = list(forces)
        self._pushes = sorted(pushes, key=lambda p: p.time)
        self.DeclareVectorOutputPort("external_force", BasicVector(3), self._calc_force)
        self.DeclareVectorOutputPort("velocity_change", BasicVector(3), self._calc_dv)

    def force_at(self, t: float) -> np.ndarray:
        """Total scheduled force at ``t`` [N]."""
        total = np.zeros(3)
        for f in self._forces:
            total += f.value(t)
        return total

    def velocity_change_at(self, t: float) -> np.ndarray:
        """Cumulative velocity change of the pushes up to ``t`` [m/s]."""
        total = np.zeros(3)
        for p in self._pushes:
            if p.time <= t:
                total += np.asarray(p.delta_v, dtype=float)
        return total

    def _calc_force(self, context, output):
        output.SetFromVector(self.force_at(context.get_time()))

    def _calc_dv(self, context, output):
        output.SetFromVector(self.velocity_change_at(context.get_time()))


class BodyForceSchedule(LeafSystem):
    """Scheduled world-frame forces on a point of a MultibodyPlant body.

    .. pydrake_system::

        name: BodyForceSchedule
        output_ports:
        - applied_spatial_force
        - force

    ``applied_spatial_force`` feeds the plant's input of that name; ``force`` (3) [N] is the
    applied force (for logging and for judging an observer).

    Args:
        body: the plant body pushed.
        forces: :class:`ForceInterval` s (summed).
        point: application point in the body frame [m].
    """

    def __init__(self, body, forces=(), point=(0.0, 0.0, 0.0)):
        super().__init__()
        from pydrake.common.value import Value
        from pydrake.multibody.plant import ExternallyAppliedSpatialForce

        self._body_index = body.index()
        self._forces = list(forces)
        self._point = as_finite_array("point", point, (3,))
        self._force_floats = [tuple(float(x) for x in f.force) for f in self._forces]
        self._idle = []  # no force: an empty list for the plant
        self._last = (None, None)  # (force tuple, its one-element list), reused while equal
        # without forces both outputs are constants: computed once, not at every step
        depends = {self.time_ticket()} if self._forces else {self.nothing_ticket()}
        self.DeclareAbstractOutputPort(
            "applied_spatial_force", lambda: Value([ExternallyAppliedSpatialForce()]),
            self._calc_spatial, prerequisites_of_calc=depends)
        self.DeclareVectorOutputPort("force", BasicVector(3), self._calc_force,
                                     prerequisites_of_calc=depends)

    def _force_tuple(self, t: float) -> tuple:
        """Total force at ``t`` [N] as three floats (evaluated every tick)."""
        fx = fy = fz = 0.0
        for interval, (x, y, z) in zip(self._forces, self._force_floats):
            c = interval.factor(t)
            if c:
                fx += c * x
                fy += c * y
                fz += c * z
        return fx, fy, fz

    def force_at(self, t: float) -> np.ndarray:
        """Total force at ``t`` [N]."""
        return np.array(self._force_tuple(t))

    def _calc_spatial(self, context, output):
        force = self._force_tuple(context.get_time())
        if force == (0.0, 0.0, 0.0):
            output.set_value(self._idle)
            return
        if force != self._last[0]:
            from pydrake.multibody.math import SpatialForce
            from pydrake.multibody.plant import ExternallyAppliedSpatialForce

            push = ExternallyAppliedSpatialForce()
            push.body_index = self._body_index
            push.p_BoBq_B = self._point
            push.F_Bq_W = SpatialForce(np.zeros(3), np.array(force))
            self._last = (force, [push])
        output.set_value(self._last[1])

    def _calc_force(self, context, output):
        output.SetFromVector(self.force_at(context.get_time()))
