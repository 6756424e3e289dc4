"""Pure-numpy BID running core (thesis chapter 6).

Entry point: :func:`plan_bid_inputs` of one :class:`BidInputs` (or :func:`plan_bid` with its
fields by keyword) → :class:`BidPlan` (desired CoM force, foot aim points, previewed
touch-down/take-off states and stance polynomials). Building blocks: flight and touch-down
prediction (:mod:`.flight`), stance boundary conditions (:mod:`.stance_profiles`), force
focusing (:mod:`.focusing`), the per-stance preview kernel (:mod:`.preview`), gait design and
leg-length feasibility (:mod:`.feasibility`), foot targets (:mod:`.footholds`). Per-tick
control of the point-foot biped: the gait phases (:mod:`.gait_phase`), the controller
(:mod:`.bid_controller`), its memory and stance force (:mod:`.run_memory`) and the periodic
gait of its terminal constraint (:mod:`.periodic_gait`).
"""

from loco_drake.running.bid_controller import BidRunningController
from loco_drake.running.bid_inputs import BidInputs
from loco_drake.running.bid_params import BidPlannerParams
from loco_drake.running.bid_plan import BidPlan, plan_bid, plan_bid_inputs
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
from loco_drake.running.gait_phase import GaitState, running_gait_transition
from loco_drake.running.periodic_gait import periodic_perturbation_response, periodic_takeoff_gains
from loco_drake.running.run_memory import RunMemory, StanceRecord, stance_leg_force
from loco_drake.running.stance_profiles import stance_feedback_takeoff

__all__ = [
    "GRAVITY",
    "BidInputs",
    "BidPlan",
    "BidPlannerParams",
    "BidRunningController",
    "GaitDesignConfig",
    "GaitState",
    "RunMemory",
    "RunningGait",
    "StanceRecord",
    "TouchdownPrediction",
    "avoid_leg_crossover",
    "design_gait",
    "footholds_from_command",
    "force_line_intersection",
    "intersection_statistics",
    "leash_reference_offset",
    "periodic_perturbation_response",
    "periodic_takeoff_gains",
    "plan_bid",
    "plan_bid_inputs",
    "plan_bid_with_leg_length_limit",
    "predict_touchdown",
    "project_to_point_foot",
    "reference_pose",
    "running_gait_transition",
    "stance_feedback_takeoff",
    "stance_leg_force",
    "touchdown_leg_lengths",
]
