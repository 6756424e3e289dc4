"""A vector source that evaluates a function of time (e.g. a joystick/velocity command)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem


class TimeFunctionSource(LeafSystem):
    """Outputs ``fn(t)`` (``size`` numbers).

    .. pydrake_system::

        name: TimeFunctionSource
        output_ports:
        - <name>
    """

    def __init__(self, fn, size: int, name: str = "y"):
        super().__init__()
        self._fn = fn
        self.DeclareVectorOutputPort(name, BasicVector(int(size)), self._calc)

    def _calc(self, context, output):
        output.SetFromVector(np.asarray(self._fn(context.get_time()), dtype=float))
