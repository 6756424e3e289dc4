"""Footstep source driven by a walking-velocity command (joystick-like)."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import check_positive
from loco_drake.walking.footstep_generation import (
    FootstepLimits,
    extend_with_velocity,
    make_plan,
    velocity_walk,
)
from loco_drake.walking.footsteps import FootstepPlan


class VelocityFootstepSource(LeafSystem):
    """Publishes a ``FootstepPlan`` extrapolated from the current velocity command.

    .. pydrake_system::

        name: VelocityFootstepSource
        input_ports:
        - velocity_command (optional)
        output_ports:
        - footstep_plan

    ``velocity_command`` is ``(v_x, v_y, ω_z)`` (3) in the walking frame [m/s, m/s, rad/s]
    (zero when unconnected).  Every ``period`` [s] a periodic unrestricted update, during
    step ``k``, keeps the footholds ``0 … k+1`` of the stored plan (past steps and the
    target of the current swing are frozen) and extrapolates the later ones from the current
    command held constant (:func:`~loco_drake.walking.footstep_generation.velocity_walk`,
    each step clamped to the reach); the last two footholds stay side by side, so the walk
    of ``num_steps`` footholds ends at rest.  ``footstep_plan`` publishes the stored plan.

    Args:
        num_steps: number of footholds K (≥ 3).
        start: initial walking frame ``(x, y, ψ)`` [m, m, rad] of the feet.
        step_width: lateral distance of the feet [m].
        step_time, double_support_time, start_time: plan timing [s].
        limits: reach limits; height_fn: ground height ``h(x, y)`` [m].
        period: update period [s].
    """

    def __init__(self, num_steps: int = 20, start=(0.0, 0.0, 0.0), step_width: float = 0.2,
                 step_time: float = 0.8, double_support_time: float = 0.2,
                 start_time: float = 0.0, limits: FootstepLimits | None = None,
                 height_fn=None, period: float = 0.05):
        super().__init__()
        check_positive("period", period)
        if int(num_steps) != num_steps or num_steps < 3:
            raise ConfigError(f"num_steps={num_steps!r} must be an integer >= 3")
        self._limits = FootstepLimits() if limits is None else limits
        self._step_width = step_width
        self._height_fn = height_fn
        plan = velocity_walk(lambda t: (0.0, 0.0, 0.0), int(num_steps), step_width, start,
                             height_fn=height_fn, limits=self._limits, step_time=step_time,
                             double_support_time=double_support_time, start_time=start_time)
        self._initial_plan = plan
        self._command_port = self.DeclareVectorInputPort("velocity_command", 3)
        self._plan_index = self.DeclareAbstractState(AbstractValue.Make(plan))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._update)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        self.DeclareAbstractOutputPort(
            "footstep_plan", lambda: AbstractValue.Make(plan), self._calc_plan,
            prerequisites_of_calc={self.abstract_state_ticket(self._plan_index)})

    @property
    def initial_plan(self) -> FootstepPlan:
        """The plan at rest (zero command), also the output's model value."""
        return self._initial_plan

    def _update(self, context, state):
        old = context.get_abstract_state(self._plan_index).get_value()
        cmd = (self._command_port.Eval(context) if self._command_port.HasValue(context)
               else np.zeros(3))
        cmd = tuple(float(c) for c in cmd)
        keep = min(old.step_index(context.get_time()) + 2, old.num_steps)
        # A plan extended with (keep, cmd) extends to itself again: the extension reads only
        # footholds 0…keep-1, which it keeps.  The plan's memo remembers that pair, so a
        # steady command costs one extension per step instead of one per tick.
        key = ("velocity_extension", id(self))
        if old._cache.get(key) == (keep, cmd):
            return
        times = np.zeros(old.num_steps)
        F, Y = extend_with_velocity(old.footholds[:keep], old.yaws[:keep], old.sides,
                                    lambda t: cmd, times, old.step_time, self._step_width,
                                    self._limits, self._height_fn)
        if np.array_equal(F, old.footholds) and np.array_equal(Y, old.yaws):
            old._cache[key] = (keep, cmd)
            return
        plan = make_plan(F, old.sides, Y, old.step_time, old.double_support_time,
                         old.start_time, self._limits)
        plan._cache[key] = (keep, cmd)
        state.get_mutable_abstract_state(self._plan_index).set_value(plan)

    def _calc_plan(self, context, output):
        output.set_value(context.get_abstract_state(self._plan_index).get_value())


def AddVelocityFootstepSource(builder, **kwargs) -> VelocityFootstepSource:
    """Add a :class:`VelocityFootstepSource` named ``footstep_source`` to ``builder``."""
    system = builder.AddSystem(VelocityFootstepSource(**kwargs))
    system.set_name("footstep_source")
    return system
