description: curving run, 0.5 rad/s for 3 s, leg cross-over avoidance
joystick:
  speed: 1.5
  ramp_time: 2.0
  crossover_clearance: 0.05
  yaw_rate_points:
    - [3.0, 0.5]
    - [6.0, 0.0]
