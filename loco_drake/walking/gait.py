"""Gait phases of whole-body walking from a footstep plan's timing.

Conventions (on top of :class:`~loco_drake.walking.footsteps.FootstepPlan`, whose step ``k``
occupies ``[t_k, t_k + T)``, ``t_k = start_time + k T``):

- ``footholds[0]`` and ``footholds[1]`` are the initial feet; both stand on the ground.
- Step 0 is the initial double support (the whole step, and any time before ``start_time``).
- Step ``k`` with ``1 ≤ k ≤ K-2``: double support ``[t_k, t_k + T_ds)`` transferring the weight
  onto foot ``k``, then single support on foot ``k`` while the foot standing on
  ``footholds[k-1]`` swings to ``footholds[k+1]``; the swing lasts ``T_ss = T - T_ds`` [s]
  and ends with the touch-down that starts step ``k+1``.
- Step ``K-1`` is the final double support on ``footholds[K-2]`` and ``footholds[K-1]``; it
  lasts forever (the walk has ended).

The sides of consecutive footholds must alternate and ``double_support_time`` must be > 0
(:func:`check_gait_plan`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.walking.footsteps import LEFT, RIGHT, FootstepPlan

DOUBLE, SINGLE = "double", "single"


@dataclass(frozen=True)
class GaitPhase:
    """The gait at one instant.

    Attributes:
        step_index: active step ``k`` (clamped to ``[0, K-1]``).
        phase: ``"double"`` or ``"single"`` support.
        contact: ``(left, right)`` feet in contact.
        stance_side: side of ``footholds[k]``, the foot that carries (or receives) the weight.
        swing_side: side of the swinging foot in single support, else ``None``.
        swing_from, swing_to: foothold indices ``k-1`` and ``k+1`` of the swing, else ``None``.
        swing_progress: ``s = (t - t_liftoff)/T_ss`` ∈ [0, 1] in single support, else 0 [-].
        time_in_phase: time since the phase began [s] (≥ 0).
        phase_duration: length of the phase [s] (``inf`` for the final double support).
    """

    step_index: int
    phase: str
    contact: tuple[bool, bool]
    stance_side: str
    swing_side: str | None
    swing_from: int | None
    swing_to: int | None
    swing_progress: float
    time_in_phase: float
    phase_duration: float

    @property
    def contact_vector(self) -> np.ndarray:
        """Contact state ``[left, right]`` as floats (1 in contact, 0 not)."""
        return np.array([float(self.contact[0]), float(self.contact[1])])

    @property
    def is_single_support(self) -> bool:
        """True while a foot swings."""
        return self.phase == SINGLE


def check_gait_plan(plan: FootstepPlan) -> FootstepPlan:
    """Raise :class:`ConfigError` unless the plan suits whole-body walking; return it.

    Checks ``double_support_time > 0`` and alternating sides.  The result is cached on the
    (immutable) plan, so calling this every control tick costs a dictionary look-up.
    """
    if plan._cache.get("gait_checked"):
        return plan
    if not plan.double_support_time > 0.0:
        raise ConfigError(
            f"double_support_time={plan.double_support_time!r} must be > 0 for whole-body "
            "walking (the eCMP moves from foot to foot in double support)"
        )
    for k in range(1, plan.num_steps):
        if plan.sides[k] == plan.sides[k - 1]:
            raise ConfigError(
                f"sides[{k}]={plan.sides[k]!r} repeats sides[{k - 1}]: sides must alternate"
            )
    plan._cache["gait_checked"] = True
    return plan


def single_support_time(plan: FootstepPlan) -> float:
    """Swing duration ``T_ss = step_time - double_support_time`` [s]."""
    return plan.step_time - plan.double_support_time


def liftoff_time(plan: FootstepPlan, k: int) -> float:
    """Time [s] at which the swing of step ``k`` (``footholds[k-1] → footholds[k+1]``) begins."""
    return plan.step_start(k) + plan.double_support_time


def touchdown_time(plan: FootstepPlan, k: int) -> float:
    """Time [s] at which the swing of step ``k`` lands on ``footholds[k+1]`` (= ``t_{k+1}``)."""
    return plan.step_start(k + 1)


def has_swing(plan: FootstepPlan, k: int) -> bool:
    """True if step ``k`` has a single-support phase (``1 ≤ k ≤ K-2``)."""
    return 1 <= k <= plan.num_steps - 2


def gait_phase(plan: FootstepPlan, t: float) -> GaitPhase:
    """Gait phase at time ``t`` [s] (see the module docstring for the conventions)."""
    check_gait_plan(plan)
    k = plan.step_index(t)
    t_k = plan.step_start(k)
    stance = plan.sides[k]
    both = (True, True)
    if k == 0:
        return GaitPhase(0, DOUBLE, both, stance, None, None, None, 0.0,
                         max(t - plan.start_time, 0.0), plan.step_time)
    if k == plan.num_steps - 1:
        return GaitPhase(k, DOUBLE, both, stance, None, None, None, 0.0,
                         max(t - t_k, 0.0), math.inf)
    t_ds = plan.double_support_time
    if t < t_k + t_ds:
        return GaitPhase(k, DOUBLE, both, stance, None, None, None, 0.0,
                         max(t - t_k, 0.0), t_ds)
    t_ss = plan.step_time - t_ds
    tau = min(max(t - t_k - t_ds, 0.0), t_ss)
    swing = plan.sides[k - 1]
    contact = (stance == LEFT, stance == RIGHT)
    return GaitPhase(k, SINGLE, contact, stance, swing, k - 1, k + 1, tau / t_ss, tau, t_ss)


def swing_step(plan: FootstepPlan, t: float) -> int:
    """Step ``k`` whose foot swings at ``t`` [s], or -1 in double support.

    The same as ``gait_phase(plan, t)``'s ``step_index`` if it ``is_single_support``, for
    callers that need only this (the swing planner, every tick).
    """
    k = plan.step_index(t)
    if not 1 <= k <= plan.num_steps - 2 or t < plan.step_start(k) + plan.double_support_time:
        return -1
    return k


def contact_flags(plan: FootstepPlan, t: float) -> list[float]:
    """``[left, right]`` contact flags (1.0/0.0) at ``t`` [s]: :func:`contact_state` without
    building the :class:`GaitPhase` (the gait state machine publishes this every tick)."""
    k = swing_step(plan, t)
    if k < 0:
        return [1.0, 1.0]
    return [1.0, 0.0] if plan.sides[k] == LEFT else [0.0, 1.0]


def step_index(plan: FootstepPlan, t: float) -> int:
    """Active step index at ``t`` [s]."""
    return gait_phase(plan, t).step_index


def contact_state(plan: FootstepPlan, t: float) -> np.ndarray:
    """``[left, right]`` contact flags (1.0/0.0) at ``t`` [s]."""
    return gait_phase(plan, t).contact_vector


def swing_side(plan: FootstepPlan, t: float) -> str | None:
    """Side of the swinging foot at ``t`` [s], ``None`` in double support."""
    return gait_phase(plan, t).swing_side


def swing_progress(plan: FootstepPlan, t: float) -> float:
    """Swing progress ``s`` ∈ [0, 1] at ``t`` [s] (0 in double support)."""
    return gait_phase(plan, t).swing_progress


def foothold_indices(plan: FootstepPlan, t: float) -> dict:
    """Foothold index of each foot at ``t`` [s]: ``{"left": i, "right": j}``.

    A foot in contact stands on its foothold; the swinging foot is mapped to the foothold it
    lifted off from (its target is ``k + 1``).
    """
    k = plan.step_index(t)
    other = 1 if k == 0 else k - 1
    return {plan.sides[k]: k, plan.sides[other]: other}
