"""A constant world-frame push on one body for a while, as a LeafSystem."""

import numpy as np
from pydrake.common.value import Value
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem


class TorsoPush(LeafSystem):
    """A constant world-frame force on a body during ``[start, start + duration)``.

    .. pydrake_system::

        name: TorsoPush
        output_ports:
        - applied_spatial_force
        - push_force

    ``applied_spatial_force`` feeds the plant's input of the same name; ``push_force``
    (3) [N] is the applied force for logging.
    """

    def __init__(self, body, force, start: float, duration: float, point=(0.0, 0.0, 0.0)):
        super().__init__()
        self._body_index = body.index()
        self._force = np.asarray(force, dtype=float)
        self._start = float(start)
        self._end = float(start) + float(duration)
        self._point = np.asarray(point, dtype=float)
        push = ExternallyAppliedSpatialForce()
        push.body_index = self._body_index
        push.p_BoBq_B = self._point
        push.F_Bq_W = SpatialForce(np.zeros(3), self._force)
        self._active, self._idle = [push], []  # the two possible outputs, built once
        # a push that never acts: both outputs are constants, computed once, not every step
        acts = bool(np.any(self._force != 0.0)) and self._end > self._start
        depends = {self.time_ticket()} if acts else {self.nothing_ticket()}
        self.DeclareAbstractOutputPort(
            "applied_spatial_force", lambda: Value([ExternallyAppliedSpatialForce()]),
            self._calc_spatial, prerequisites_of_calc=depends)
        self.DeclareVectorOutputPort("push_force", 3, self._calc_force,
                                     prerequisites_of_calc=depends)

    def force_at(self, t: float) -> np.ndarray:
        """[N] the push at time ``t`` [s]."""
        return self._force if self._start <= t < self._end else np.zeros(3)

    def _calc_spatial(self, context, output) -> None:
        t = context.get_time()
        output.set_value(self._active if self._start <= t < self._end else self._idle)

    def _calc_force(self, context, output) -> None:
        output.SetFromVector(self.force_at(context.get_time()))
