description: >-
  speed ramp from rest to 3 m/s with f_flight = 0.6, straight legs at touch-down and a 0.04 m
  apex above it, then steady, the joint speed limits off as in the thesis' 5 m/s run:
  3.5 m/s also holds 10 s, 3.75 m/s falls (it holds with --synchronous)
joystick:
  speed: 3.0
gait:
  flight_fraction: 0.6
  touchdown_leg_ratio: 1.0
  apex_above_touchdown: 0.04
velocity_limits: "off"
