description: a velocity command changing speed and heading over time
footsteps:
  kind: velocity
  num_steps: 16
  velocity_segments:
    - [0.0, 0.25, 0.0, 0.0]
    - [4.0, 0.3, 0.0, 0.25]
    - [8.0, 0.15, 0.05, 0.0]
