description: a 0.1 s torso push while walking (see --push-force, --push-direction)
footsteps:
  num_steps: 12
push:
  force: 150.0
  start: 3.3
