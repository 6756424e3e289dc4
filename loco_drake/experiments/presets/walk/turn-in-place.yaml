description: turning on the spot, 0.35 rad per pair of steps
footsteps:
  kind: turn_in_place
  num_steps: 12
