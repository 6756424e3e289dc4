description: sideways force growing 0 → 150 N over 10 s while walking (Fig. 5.16)
num_steps: 22
lean_force: 150.0
observer_gain: 20.0
