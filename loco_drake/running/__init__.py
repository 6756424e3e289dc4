"""Pure-numpy BID running core (thesis chapter 6).

Entry point: :func:`plan_bid` → :class:`BidPlan` (desired CoM force, foot aim points,
previewed touch-down/take-off states and stance polynomials). Building blocks: flight and
touch-down prediction (:mod:`.flight`), stance boundary conditions (:mod:`.stance_profiles`),
force focusing (:mod:`.focusing`), the per-stance preview kernel (:mod:`.preview`), gait
design and leg-length feasibility (:mod:`.feasibility`), foot targets (:mod:`.footholds`).
"""

from loco_drake.running.bid_plan import BidPlan, plan_bid
from loco_drake.running.feasibility import (
    GaitDesignConfig,
    RunningGait,
    design_gait,
    plan_bid_with_leg_length_limit,
    project_to_point_foot,
    touchdown_leg_lengths,
)
from loco_drake.running.flight import GRAVITY, TouchdownPrediction, predict_touchdown
from loco_drake.running.focusing import force_line_intersection, intersection_statistics
from loco_drake.running.footholds import (
    avoid_leg_crossover,
    footholds_from_command,
    leash_reference_offset,
    reference_pose,
)
from loco_drake.running.stance_profiles import stance_feedback_takeoff

__all__ = [
    "GRAVITY",
    "BidPlan",
    "GaitDesignConfig",
    "RunningGait",
    "TouchdownPrediction",
    "avoid_leg_crossover",
    "design_gait",
    "footholds_from_command",
    "force_line_intersection",
    "intersection_statistics",
    "leash_reference_offset",
    "plan_bid",
    "plan_bid_with_leg_length_limit",
    "predict_touchdown",
    "project_to_point_foot",
    "reference_pose",
    "stance_feedback_takeoff",
    "touchdown_leg_lengths",
]
