"""Momentum-based disturbance observer as a discrete-time system (thesis 5.68–5.76)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from loco_drake.walking.observer import DisturbanceObserver, DisturbanceObserverParams


class DisturbanceObserverSystem(LeafSystem):
    """Estimates the unknown force on the CoM from its velocity and the known forces.

    .. pydrake_system::

        name: DisturbanceObserverSystem
        input_ports:
        - com_state
        - known_force
        output_ports:
        - perturbation_estimate

    ``com_state`` is ``[x; ẋ]`` (6) [m, m/s]; ``known_force`` (3) [N] the known forces on
    the CoM except gravity (e.g. the sum of the leg forces), to which the system adds
    ``m g_vec``.  Discrete state ``[p̂; F̂]`` is updated every ``params.dt`` [s] by
    (5.75–5.76), starting from ``p̂_0 = m ẋ_0`` at initialization.
    """

    def __init__(self, params: DisturbanceObserverParams, gravity: float = 9.81):
        super().__init__()
        self._observer = DisturbanceObserver(params)
        self._gravity_force = np.array([0.0, 0.0, -params.mass * gravity])
        self._state_port = self.DeclareVectorInputPort("com_state", 6)
        self._force_port = self.DeclareVectorInputPort("known_force", 3)
        self._index = self.DeclareDiscreteState(6)
        self.DeclarePeriodicDiscreteUpdateEvent(params.dt, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclareVectorOutputPort(
            "perturbation_estimate", BasicVector(3), self._calc_estimate,
            prerequisites_of_calc={self.discrete_state_ticket(self._index)},
        )

    def _initialize(self, context, discrete_state):
        xd = self._state_port.Eval(context)[3:]
        p_hat = self._observer.initial_state(xd)
        discrete_state.set_value(self._index, np.concatenate([p_hat, np.zeros(3)]))

    def _update(self, context, discrete_state):
        xd = self._state_port.Eval(context)[3:]
        known = self._force_port.Eval(context) + self._gravity_force
        p_hat = context.get_discrete_state(self._index).get_value()[:3]
        p_next, f_hat = self._observer.update(p_hat, xd, known)
        discrete_state.set_value(self._index, np.concatenate([p_next, f_hat]))

    def _calc_estimate(self, context, output):
        output.SetFromVector(context.get_discrete_state(self._index).get_value()[3:])


def AddDisturbanceObserver(builder, params, gravity=9.81) -> DisturbanceObserverSystem:
    """Add a :class:`DisturbanceObserverSystem` named ``disturbance_observer``."""
    system = builder.AddSystem(DisturbanceObserverSystem(params, gravity))
    system.set_name("disturbance_observer")
    return system
