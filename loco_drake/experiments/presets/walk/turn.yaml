description: a curved path of radius 1.2 m
footsteps:
  kind: curved
  step_length: 0.2
  turn_radius: 1.2
