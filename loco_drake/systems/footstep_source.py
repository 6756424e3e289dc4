"""Footstep source: publishes a :class:`~loco_drake.walking.footsteps.FootstepPlan`."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from loco_drake.walking.footsteps import FootstepPlan


class FootstepSource(LeafSystem):
    """A fixed list of footholds with their timing.

    .. pydrake_system::

        name: FootstepSource
        output_ports:
        - footstep_plan

    Args:
        plan: the footstep plan it publishes (abstract output of type ``FootstepPlan``).
    """

    def __init__(self, plan: FootstepPlan):
        super().__init__()
        if not isinstance(plan, FootstepPlan):
            raise TypeError(f"plan must be a FootstepPlan, got {type(plan).__name__}")
        self._plan = plan
        # a constant: computed once, not again at every time step
        self.DeclareAbstractOutputPort(
            "footstep_plan", lambda: AbstractValue.Make(plan), self._calc_plan,
            prerequisites_of_calc={self.nothing_ticket()})

    @property
    def plan(self) -> FootstepPlan:
        """The published plan."""
        return self._plan

    def _calc_plan(self, context, output):
        output.set_value(self._plan)


def AddFootstepSource(builder, plan: FootstepPlan) -> FootstepSource:
    """Add a :class:`FootstepSource` named ``footstep_source`` to ``builder``."""
    source = builder.AddSystem(FootstepSource(plan))
    source.set_name("footstep_source")
    return source
