"""Pure-numpy DCM walking core (thesis chapter 5).

- :mod:`.lip`: linear inverted pendulum and 2D Capture Point (5.2)–(5.19).
- :mod:`.dcm_plan`: closed-form DCM plans over eCMP transitions and step-adjustment gains
  (5.34)–(5.45), (5.64)–(5.67).
- :mod:`.tracking`: DCM tracking and leaning force laws (5.46)–(5.63), (5.77)–(5.86).
- :mod:`.observer`: momentum-based disturbance observer (5.68)–(5.76).
- :mod:`.step_adjustment`: point-foot step adjustment of §5.4.1 and (5.87).
"""

from loco_drake.walking.dcm_plan import (
    DcmPlan,
    DcmPlanner,
    first_affected_transition,
    plan_dcm,
    step_adjustment_gains,
    step_adjustment_offset,
)
from loco_drake.walking.observer import DisturbanceObserver, DisturbanceObserverParams
from loco_drake.walking.step_adjustment import (
    adjust_waypoints,
    adjusted_foothold,
    ideal_constant_vrp,
    predict_state,
    project_ecmp_point_foot,
)
from loco_drake.walking.tracking import (
    DcmTrackingGains,
    DcmTwoGainTrackingGains,
    dcm_from_state,
    desired_external_force,
    desired_vrp,
    ecmp_from_force,
)

__all__ = [
    "DcmPlan",
    "DcmPlanner",
    "DcmTrackingGains",
    "DcmTwoGainTrackingGains",
    "DisturbanceObserver",
    "DisturbanceObserverParams",
    "adjust_waypoints",
    "adjusted_foothold",
    "dcm_from_state",
    "desired_external_force",
    "desired_vrp",
    "ecmp_from_force",
    "first_affected_transition",
    "ideal_constant_vrp",
    "plan_dcm",
    "predict_state",
    "project_ecmp_point_foot",
    "step_adjustment_gains",
    "step_adjustment_offset",
]
