description: "the height changes of Fig. 5.12: +12 +12 +12 −12 −12 −12 +10 +5 +3 −18 cm"
footsteps:
  kind: stairs
  step_time: 1.2
  double_support_time: 0.3
swing:
  clearance: 0.10
dcm:
  com_height_offset: -0.05
wbc:
  foot_angular_scale: 0.1
  posture_weight: 0.1
