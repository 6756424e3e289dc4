# The walking push-recovery map: 8 directions x 3 onsets (double support, early and late
# single support of the mid-walk step) of a 0.1 s push at the pelvis, the strongest
# survived force bisected per direction to 3 N, on a 10-foothold walk.
#   loco-drake campaign push --spec walk_push_map.yaml --out push-map
# Its expect-fall twin: the same with --set dcm.step_adjustment=false.
experiment: walk
scenario: flat
directions: 8
phases: [0.1, 0.4, 0.8]
durations: [0.1]
bisection: {low: 0.0, high: 400.0, tolerance: 3.0, max_value: 3200.0}
settings:
  footsteps.num_steps: 10
