description: >-
  speed ramp from rest to 3 m/s with f_flight = 0.6, straight legs at touch-down and a 0.04 m
  apex above it, then steady, the joint speed limits off as in the thesis' 5 m/s run, a
  compliant stance foot in the QP (stance-foot weight 3e3 with a 20 1/s velocity damping, so
  that the QP keeps delivering the late-stance force as the heel starts to lift) and a light
  posture task on the swinging leg (0.2 of its weight, so that the posture damping does not
  hold back the swing): 4 and 4.25 m/s also hold 10 s in each of 5 runs with the ramp or step
  width varied, in both controller modes; 4.5 m/s holds in 3 of 10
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
  swing_leg_posture_scale: 0.2
