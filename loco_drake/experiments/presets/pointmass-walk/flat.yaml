description: 16 steps on flat ground, no perturbation
