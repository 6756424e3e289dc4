"""Momentum-based disturbance observer as a discrete-time system (thesis 5.68–5.76)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from loco_drake.tools.validation import check_choice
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
    ``m g_vec``.  The discrete state, two groups ``p̂`` (3) and ``F̂`` (3), is updated every
    ``params.dt`` [s] by (5.75–5.76), starting from ``p̂_0 = m ẋ_0`` at initialization;
    ``perturbation_estimate`` is the ``F̂`` group.

    ``known_force_timing`` says over which interval ``known_force`` acts:

    * ``"next"``: over the coming interval (a commanded force held by a zero-order hold,
      as in the point-mass model): :meth:`DisturbanceObserver.step`;
    * ``"last"``: over the interval that just ended (a measured contact force, e.g. a
      plant's sampled contact output, reported after the step that applied it):
      :meth:`DisturbanceObserver.step_measured`; the momentum group then holds the
      prediction ``p̂_{k-1} + F̂_{k-1} Δt``.
    """

    TIMINGS = ("next", "last")

    def __init__(self, params: DisturbanceObserverParams, gravity: float = 9.81,
                 known_force_timing: str = "next"):
        super().__init__()
        check_choice("known_force_timing", known_force_timing, self.TIMINGS)
        self._measured = known_force_timing == "last"
        self._observer = DisturbanceObserver(params)
        self._dt = params.dt
        self._gravity_force = (0.0, 0.0, -params.mass * gravity)
        self._state_port = self.DeclareVectorInputPort("com_state", 6)
        self._force_port = self.DeclareVectorInputPort("known_force", 3)
        # two groups, so the estimate is published straight from the state (no callback)
        self._momentum_index = self.DeclareDiscreteState(3)
        self._estimate_index = self.DeclareDiscreteState(3)
        self.DeclarePeriodicDiscreteUpdateEvent(params.dt, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclareStateOutputPort("perturbation_estimate", self._estimate_index)

    def _initialize(self, context, discrete_state):
        xd = self._state_port.Eval(context)[3:]
        p0 = self._observer.initial_state(xd)
        if self._measured:  # the first tick's p̂ equals m ẋ_0 (no estimate at the start)
            p0 = p0 - (self._force_port.Eval(context) + self._gravity_force) * self._dt
        discrete_state.set_value(self._momentum_index, p0)
        discrete_state.set_value(self._estimate_index, np.zeros(3))

    def _update(self, context, discrete_state):
        xd = self._state_port.Eval(context)[3:].tolist()
        measured = self._force_port.Eval(context)
        g = self._gravity_force
        known = [measured[0] + g[0], measured[1] + g[1], measured[2] + g[2]]
        p_hat = context.get_discrete_state(self._momentum_index).get_value().tolist()
        if self._measured:
            p_next, f_hat = self._observer.step_measured(p_hat, xd, known)
        else:
            p_next, f_hat = self._observer.step(p_hat, xd, known)
        discrete_state.set_value(self._momentum_index, p_next)
        discrete_state.set_value(self._estimate_index, f_hat)


def AddDisturbanceObserver(builder, params, gravity=9.81,
                           known_force_timing="next") -> DisturbanceObserverSystem:
    """Add a :class:`DisturbanceObserverSystem` named ``disturbance_observer``."""
    system = builder.AddSystem(DisturbanceObserverSystem(params, gravity, known_force_timing))
    system.set_name("disturbance_observer")
    return system


def AddMeasuredForceObserver(builder, plant, model_instance, mass: float, k_F: float,
                             dt: float, com_state_port, estimate_port=None,
                             force_limit: float = 500.0) -> DisturbanceObserverSystem:
    """The observer of a simulated robot: its known force is the measured total contact
    force on ``model_instance`` (a :class:`~loco_drake.systems.contact_force.ContactForceSum`
    on the plant's contact output, the force of the step just taken, so
    ``known_force_timing="last"``) and its CoM state comes from ``com_state_port``.

    Args:
        mass: [kg] the robot's mass; ``k_F`` [1/s] observer gain; ``dt`` [s] its period (the
            plant's step for the exact momentum balance); ``force_limit`` [N] output bound.
        estimate_port: an input port (e.g. a planner's ``perturbation_estimate``) to feed
            the estimate to, if given.
    """
    from loco_drake.systems.contact_force import AddContactForceSum

    observer = AddDisturbanceObserver(
        builder, DisturbanceObserverParams(mass=mass, k_F=k_F, dt=dt, force_limit=force_limit),
        known_force_timing="last")
    contact_force = AddContactForceSum(builder, plant, model_instance)
    builder.Connect(contact_force.get_output_port(), observer.GetInputPort("known_force"))
    builder.Connect(com_state_port, observer.GetInputPort("com_state"))
    if estimate_port is not None:
        builder.Connect(observer.GetOutputPort("perturbation_estimate"), estimate_port)
    return observer
