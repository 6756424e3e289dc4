description: >-
  Fig. 6.15 protocol at 2 m/s (`--speed 3` for the thesis' 3 m/s): -150 N backwards 3-4.5 s,
  80 N sideways 5.5-6.5 s; `fast`'s gait with f_flight 0.65 (straight legs at touch-down, a
  0.04 m apex, the joint speed limits off), a stiff torso task (weight 300) and a compliant
  stance foot in the QP (weight 3e3, velocity damping 5 1/s); the joystick reference is
  re-anchored to the measured CoM at every touch-down and the observer's estimate is offset
  in the stance force (with the pushes shifted by 0-0.25 s: 6 of 6 runs recover at 2 and at
  2.5 m/s, 5 of 6 at 3 m/s, settling 0.15 m behind the reference)
joystick:
  ramp_time: 2.0
  reference_leash: [0.0, 0.0]
gait:
  flight_fraction: 0.65
  touchdown_leg_ratio: 1.0
  apex_above_touchdown: 0.04
velocity_limits: "off"
wbc:
  torso_weight: 300.0
  stance_foot_weight: 3000.0
  stance_damping: 5.0
observer:
  enabled: true
forces:
  - [3.0, 4.5, -150.0, 0.0, 0.0]
  - [5.5, 6.5, 0.0, 80.0, 0.0]
