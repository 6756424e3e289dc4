description: >-
  DCM walking (0.3 m steps of 0.8 s) from standing; the single support of step 3 launches
  the first BID stance (2.6 s); the run accelerates to 2 m/s by 5.1 s, holds it and slows to
  running in place by 8.1 s; at the first touch-down after 8.2 s DCM walking takes over from
  the measured DCM and stops (also with --torque-limits model)
duration: 10.5
joystick:
  reference_leash: [0.0, 0.0]
  speed_points:
    - [0.0, 0.375]
    - [2.6, 0.375]
    - [5.1, 2.0]
    - [5.6, 2.0]
    - [8.1, 0.0]
walk_run_walk:
  walk_steps: 3
  handover_after: 8.2
