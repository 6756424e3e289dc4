description: >-
  speed ramp from rest to 3 m/s with f_flight = 0.6, then steady, the joint speed limits
  off as in the thesis' 5 m/s run: 3.25 m/s also holds 10 s, 3.5 m/s falls
joystick:
  speed: 3.0
gait:
  flight_fraction: 0.6
velocity_limits: "off"
