"""Footstep plans: contact positions with their timing.

A :class:`FootstepPlan` is the walking controllers' view of where and when the feet touch
the ground.  Step ``k`` is the contact phase on ``footholds[k]``; it begins at
``start_time + k * step_time`` and lasts ``step_time`` [s].  Step 0 is the initial stance.
For the point-foot model (thesis §5.4.1) the transitions between steps are instantaneous;
the whole-body walking adds ``double_support_time`` of each step for the weight transfer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import (
    as_finite_array,
    check_nonnegative,
    check_positive,
    short_repr,
)

LEFT, RIGHT = "left", "right"


@dataclass(frozen=True)
class FootstepPlan:
    """Planned footholds and their timing.

    Attributes:
        footholds: (K, 3) contact point of each step in world coordinates [m], K ≥ 2.
        sides: K entries, ``"left"`` or ``"right"``: the foot that stands on each foothold.
        step_time: duration of each step [s] (> 0).
        yaws: (K,) heading of the foot on each foothold [rad] (default zeros).
        double_support_time: part of each step spent in double support [s] (≥ 0, < step_time).
        start_time: time at which step 0 begins [s].
    """

    footholds: np.ndarray
    sides: tuple
    step_time: float
    yaws: np.ndarray | None = None
    double_support_time: float = 0.0
    start_time: float = 0.0
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self):
        footholds = as_finite_array("footholds", self.footholds, (None, 3))
        if footholds.shape[0] < 2:
            raise ConfigError(f"footholds has {footholds.shape[0]} rows; a plan needs at least 2")
        if isinstance(self.sides, str) or not hasattr(self.sides, "__iter__"):
            raise ConfigError(
                f"sides={short_repr(self.sides)} must be a sequence of 'left'/'right'"
            )
        sides = tuple(self.sides)
        if len(sides) != footholds.shape[0]:
            raise ConfigError(f"sides has {len(sides)} entries for {footholds.shape[0]} footholds")
        for k, side in enumerate(sides):
            if side not in (LEFT, RIGHT):
                raise ConfigError(f"sides[{k}]={short_repr(side)} must be 'left' or 'right'")
        check_positive("step_time", self.step_time)
        check_nonnegative("double_support_time", self.double_support_time)
        if self.double_support_time >= self.step_time:
            raise ConfigError(
                f"double_support_time={self.double_support_time!r} must be < "
                f"step_time={self.step_time!r}"
            )
        as_finite_array("start_time", self.start_time, ())
        yaws = np.zeros(len(sides)) if self.yaws is None else self.yaws
        yaws = as_finite_array("yaws", yaws, (len(sides),))
        footholds.setflags(write=False)
        yaws.setflags(write=False)
        object.__setattr__(self, "footholds", footholds)
        object.__setattr__(self, "sides", sides)
        object.__setattr__(self, "yaws", yaws)

    def __deepcopy__(self, memo) -> FootstepPlan:
        """The plan itself: it is immutable (frozen, read-only arrays; ``_cache`` only
        memoises facts derived from it).  Drake deep-copies abstract state around every
        update; keeping the object keeps its identity and memo for the planners."""
        return self

    @property
    def num_steps(self) -> int:
        """Number of footholds K."""
        return self.footholds.shape[0]

    @property
    def end_time(self) -> float:
        """Time at which the last step's nominal duration ends [s]."""
        return self.start_time + self.num_steps * self.step_time

    def step_index(self, t: float) -> int:
        """Index of the step active at time ``t`` [s], clamped to ``[0, K-1]``."""
        k = math.floor((t - self.start_time) / self.step_time + 1e-12)
        return min(max(k, 0), self.num_steps - 1)

    def step_start(self, k: int) -> float:
        """Start time of step ``k`` [s]."""
        return self.start_time + k * self.step_time


def straight_footholds(
    num_steps: int,
    step_length: float,
    step_width: float,
    height_fn=None,
    start=(0.0, 0.0),
    first_side: str = LEFT,
    heading: float = 0.0,
) -> tuple[np.ndarray, tuple]:
    """Footholds of a straight walk: alternating sides, ``step_length`` apart along ``heading``.

    The first step is a half step and the last two footholds stand side by side (the final
    stance), so the walk starts and ends at rest.  ``height_fn(x, y)`` gives the ground height (default flat z = 0).

    Returns:
        ``(footholds (K, 3), sides)``.
    """
    if isinstance(num_steps, bool) or not isinstance(num_steps, (int, np.integer)) or num_steps < 2:
        raise ConfigError(f"num_steps={short_repr(num_steps)} must be an integer >= 2")
    check_positive("step_width", step_width)
    as_finite_array("step_length", step_length, ())
    as_finite_array("heading", heading, ())
    as_finite_array("start", start, (2,))
    if first_side not in (LEFT, RIGHT):
        raise ConfigError(f"first_side={short_repr(first_side)} must be 'left' or 'right'")
    forward = np.array([np.cos(heading), np.sin(heading)])
    left_dir = np.array([-forward[1], forward[0]])
    sides, xy = [], []
    side = first_side
    for k in range(num_steps):
        along = max(0.0, min(k - 0.5, num_steps - 2.5)) * step_length
        lateral = 0.5 * step_width if side == LEFT else -0.5 * step_width
        xy.append(np.asarray(start) + along * forward + lateral * left_dir)
        sides.append(side)
        side = RIGHT if side == LEFT else LEFT
    xy = np.array(xy)
    z = np.zeros(num_steps) if height_fn is None else np.asarray(height_fn(xy[:, 0], xy[:, 1]))
    return np.column_stack([xy, z]), tuple(sides)
