description: running at 2 m/s on flat ground, no perturbation
duration: 6.0
