# Tune the DCM tracking gain k_xi (5.61) for the smallest mean DCM
# error of 4 walks under +-10 % mass and torso-CoM errors (the same 4 draws every trial).
#   loco-drake campaign tune --spec walk_tune_dcm_gain.yaml --out tune-k-xi
experiment: walk
scenario: flat
objective: dcm_error
trials: 20
seed: 3
samples: 4
settings:
  footsteps.num_steps: 6
parameters:
  dcm.k_xi: {low: 1.5, high: 8.0, log: true}
distributions:
  errors.mass_scale: {kind: uniform, low: 0.9, high: 1.1}
  errors.torso_com_offset: {kind: uniform, low: -0.02, high: 0.02}
