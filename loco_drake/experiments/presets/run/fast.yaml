description: >-
  speed ramp from rest to 3 m/s with f_flight = 0.6, then steady: the fastest run found that
  holds 10 s with the torque limits off (3.25 m/s falls)
joystick:
  speed: 3.0
gait:
  flight_fraction: 0.6
