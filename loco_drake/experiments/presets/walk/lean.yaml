description: sideways force growing 0 → 150 N over 10 s while walking (Fig. 5.16)
footsteps:
  num_steps: 22
lean:
  force: 150.0
observer:
  gain: 20.0
