"""Leg-force and kinematic feasibility of BID running (thesis §6.6–6.7, (6.46)–(6.53)).

* :func:`project_to_point_foot` — a point foot can only push along the leg (6.46).
* :func:`design_gait` — nominal touch-down height, apex height and stance time from the
  flight fraction, maximum stride, maximum touch-down leg length and mean speed (6.47)–(6.52).
* :func:`plan_bid_with_leg_length_limit` — the active touch-down height reduction (6.53).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from math import inf, sqrt

import numpy as np

from loco_drake.errors import ConfigError, InfeasibleError
from loco_drake.running.bid_inputs import BidInputs
from loco_drake.running.bid_plan import BidPlan, plan_bid_inputs
from loco_drake.running.flight import GRAVITY
from loco_drake.tools.validation import check_nonnegative, check_positive


def project_to_point_foot(
    force: np.ndarray, com_position: np.ndarray, foot_position: np.ndarray
) -> np.ndarray:
    """Feasible leg force of a point foot, ``F = u uᵀ F_des`` (6.46).

    Args:
        force: desired external (leg) force F_ext,des [N], (3,).
        com_position: CoM position [m], (3,).
        foot_position: point-foot position [m], (3,).

    Returns:
        The component of ``force`` along the unit vector u from CoM to foot [N], (3,).
    """
    leg = np.asarray(foot_position, dtype=float) - np.asarray(com_position, dtype=float)
    length = float(np.linalg.norm(leg))
    if not length > 0.0:
        raise ConfigError(f"foot_position={foot_position!r} coincides with com_position")
    u = leg / length
    return u * float(u @ np.asarray(force, dtype=float))


@dataclass(frozen=True)
class GaitDesignConfig:
    """Intuitive running parameters of §6.7.1.

    Attributes:
        flight_fraction: f_flight = T_f / (T_s + T_f) [-], in (0, 1).
        max_stride: Δx_stride,max, largest CoM travel per step [m].
        max_touchdown_leg_length: l_leg,TD,max [m].
        nominal_touchdown_height: Δz_TD,nominal, upper limit of the touch-down height [m].
        nominal_apex_above_touchdown: Δz_TD,apex,nominal, upper limit of apex - touch-down [m].
    """

    flight_fraction: float = 0.7
    max_stride: float = 1.4
    max_touchdown_leg_length: float = 0.86
    nominal_touchdown_height: float = 0.86
    nominal_apex_above_touchdown: float = 0.06

    def __post_init__(self) -> None:
        f = check_positive("flight_fraction", self.flight_fraction)
        if not f < 1.0:
            raise ConfigError(f"flight_fraction={self.flight_fraction!r} must be < 1")
        check_positive("max_stride", self.max_stride)
        check_positive("max_touchdown_leg_length", self.max_touchdown_leg_length)
        check_positive("nominal_touchdown_height", self.nominal_touchdown_height)
        check_positive("nominal_apex_above_touchdown", self.nominal_apex_above_touchdown)


@dataclass(frozen=True)
class RunningGait:
    """Design parameters of the BID planner for one mean speed, (6.51)–(6.52).

    Attributes:
        touchdown_height: Δz_TD,des, CoM height above the floor at touch-down [m].
        apex_height: Δz_apex,des, apex height above the floor [m].
        stance_time: T_s [s].
        flight_time: T_f [s].
        mean_speed: v_mean the design is for [m/s].
    """

    touchdown_height: float
    apex_height: float
    stance_time: float
    flight_time: float
    mean_speed: float

    @property
    def stride(self) -> float:
        """Δx_stride = v_mean (T_s + T_f) [m]."""
        return self.mean_speed * (self.stance_time + self.flight_time)

    @property
    def touchdown_leg_length(self) -> float:
        """Nominal leg length at touch-down, sqrt(Δz_TD² + (v T_s / 2)²) [m], cf. (6.50)."""
        half = 0.5 * self.mean_speed * self.stance_time
        return sqrt(self.touchdown_height**2 + half * half)


def design_gait(config: GaitDesignConfig, mean_speed: float) -> RunningGait:
    """Nominally feasible gait for ``mean_speed`` [m/s], (6.47)–(6.52).

    ``Δz_TD,apex = min(nominal, (g/8)(f_flight Δx_stride,max / v)²)`` (6.49),
    ``T_f = sqrt(8 Δz_TD,apex / g)`` (6.47), ``T_s = (1 - f_flight)/f_flight T_f`` (6.52),
    ``Δz_TD = min(nominal, sqrt(l_max² - (v T_s / 2)²))`` (6.50)–(6.51), since
    ``Δx_stride - Δx_flight = v T_s``.

    Raises:
        InfeasibleError: if half the stance travel ``v T_s / 2`` reaches
            ``max_touchdown_leg_length`` (no positive touch-down height fits).
    """
    v = check_nonnegative("mean_speed", mean_speed)
    f = config.flight_fraction
    apex_max = (GRAVITY / 8.0) * (f * config.max_stride / v) ** 2 if v > 0.0 else inf
    apex_above_td = min(config.nominal_apex_above_touchdown, apex_max)
    flight = sqrt(8.0 * apex_above_td / GRAVITY)
    stance = (1.0 - f) / f * flight
    half = 0.5 * v * stance
    leg = config.max_touchdown_leg_length
    if not half < leg:
        raise InfeasibleError(
            f"mean_speed={mean_speed!r} m/s is infeasible: half the stance travel {half:.3f} m "
            f"reaches max_touchdown_leg_length={leg!r} m (limit: (1 - flight_fraction) "
            f"max_stride / 2 = {(1.0 - f) * config.max_stride / 2.0:.3f} m)"
        )
    td = min(config.nominal_touchdown_height, sqrt(leg * leg - half * half))
    return RunningGait(td, td + apex_above_td, stance, flight, v)


def touchdown_leg_lengths(plan: BidPlan) -> np.ndarray:
    """Distance CoM → foothold at each previewed touch-down from the free one on [m]."""
    k = plan.free_index
    return np.linalg.norm(plan.touchdown_states[k:, 0] - plan.footholds[k:], axis=1)


def plan_bid_with_leg_length_limit(
    inputs: BidInputs,
    max_touchdown_leg_length: float,
    max_iterations: int = 10,
    tolerance: float = 1e-6,
) -> BidPlan:
    """:func:`~loco_drake.running.bid_plan.plan_bid_inputs` with the active touch-down height
    reduction (6.53).

    ``Δz_TD,i ← min(Δz_TD,des,i, (l_leg,TD,max / l_leg,TD,i) Δz_TD,i)`` for every previewed
    touch-down from the free one on, re-evaluating the whole preview each time, until no
    leg length exceeds the limit by more than ``tolerance`` (relative) or ``max_iterations``
    re-plannings were made.

    Args:
        inputs: the planner inputs; their ``touchdown_heights`` are the desired values
            Δz_TD,des.
        max_touchdown_leg_length: l_leg,TD,max [m].
        max_iterations: maximum number of re-plannings.
        tolerance: relative tolerance on the leg length.

    Returns:
        The last plan; ``plan.leg_length_iterations`` says how many re-plannings it took.
    """
    limit = check_positive("max_touchdown_leg_length", max_touchdown_leg_length)
    desired = inputs.touchdown_heights
    heights = desired.copy()
    plan = plan_bid_inputs(dataclasses.replace(inputs, touchdown_heights=heights.copy()))
    iterations = 0
    while iterations < max_iterations:
        legs = touchdown_leg_lengths(plan)
        if np.all(legs <= limit * (1.0 + tolerance)):
            break
        k = plan.free_index
        heights[k:] = np.minimum(desired[k:], limit / legs * plan.touchdown_heights[k:])
        plan = plan_bid_inputs(dataclasses.replace(inputs, touchdown_heights=heights.copy()))
        iterations += 1
    return dataclasses.replace(plan, leg_length_iterations=iterations)
