"""Noise on a measured state vector: ``y = x + n``, ``n`` drawn afresh every period."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from loco_drake.tools.validation import as_finite_array, check_positive


class AdditiveStateNoise(LeafSystem):
    """Adds zero-mean Gaussian noise of standard deviations ``std`` to its input.

    .. pydrake_system::

        name: AdditiveStateNoise
        input_ports:
        - state
        output_ports:
        - measured_state

    ``measured_state = state + n_k`` (direct feedthrough), with the sample ``n_k`` (one per
    entry, ``N(0, std_i^2)``) held in discrete state and drawn anew every ``period`` [s]
    from a ``numpy`` generator seeded with ``seed``, so a run is reproducible. An entry of
    ``std`` that is 0 passes its input unchanged (e.g. quaternion components).

    The generator lives on the system: it supports one Context at a time (a new
    Context restarts nothing; rebuild the system to replay a run).

    Args:
        std: (n,) standard deviations, in the units of the input entries (≥ 0, finite).
        period: [s] how often a new sample is drawn (> 0).
        seed: seed of the generator (integer ≥ 0).
    """

    def __init__(self, std, period: float, seed: int = 0) -> None:
        super().__init__()
        self._std = as_finite_array("std", std)
        if self._std.ndim != 1 or np.any(self._std < 0.0):
            raise ValueError(f"std={std!r} must be a vector of standard deviations >= 0")
        check_positive("period", period)
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed={seed!r} must be an integer >= 0")
        self._rng = np.random.default_rng(int(seed))
        n = self._std.size
        self._input = self.DeclareVectorInputPort("state", n)
        self._noise = self.DeclareDiscreteState(n)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._draw)
        self.DeclareVectorOutputPort("measured_state", BasicVector(n), self._output)

    def _draw(self, context, discrete_state) -> None:
        discrete_state.get_mutable_vector(self._noise).SetFromVector(
            self._std * self._rng.standard_normal(self._std.size))

    def _output(self, context, output) -> None:
        output.SetFromVector(self._input.Eval(context)
                             + context.get_discrete_state(self._noise).get_value())
