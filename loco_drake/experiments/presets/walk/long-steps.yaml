description: 0.6 m steps with the CoM 10 cm lower (0.70 m steps walk too; Atlas reached 0.70 m with this planner)
footsteps:
  num_steps: 10
  step_length: 0.6
dcm:
  com_height_offset: -0.10
wbc:
  foot_angular_scale: 0.1
  posture_weight: 0.1
