description: >-
  Fig. 6.15 protocol at 2 m/s (f_flight 0.6; the thesis pushes TORO at 3/5 of its top speed,
  this is 2/3 of the model's 3 m/s): -150 N backwards 3-4.5 s, 80 N sideways 5.5-6.5 s; the
  joystick reference is re-anchored to the measured CoM at every touch-down and the
  observer's estimate is offset in the stance force (6 of 6 runs with the pushes shifted by
  0-0.25 s recover)
joystick:
  ramp_time: 2.0
  reference_leash: [0.0, 0.0]
gait:
  flight_fraction: 0.6
observer:
  enabled: true
forces:
  - [3.0, 4.5, -150.0, 0.0, 0.0]
  - [5.5, 6.5, 0.0, 80.0, 0.0]
