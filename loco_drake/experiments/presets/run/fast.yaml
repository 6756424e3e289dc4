description: >-
  speed ramp from rest to 3 m/s with f_flight = 0.6, straight legs at touch-down and a 0.04 m
  apex above it, then steady, the joint speed limits off as in the thesis' 5 m/s run, and a
  compliant stance foot in the QP (stance-foot weight 3e3 with a 20 1/s velocity damping, so
  that the QP keeps delivering the late-stance force as the heel starts to lift): 3.9 and
  4 m/s also hold 10 s (4 m/s in 6 of 8 runs with the ramp or step width varied), 4.1 m/s
  falls
joystick:
  speed: 3.0
gait:
  flight_fraction: 0.6
  touchdown_leg_ratio: 1.0
  apex_above_touchdown: 0.04
velocity_limits: "off"
wbc:
  stance_foot_weight: 3000.0
  stance_damping: 20.0
