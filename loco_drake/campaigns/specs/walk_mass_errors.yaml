# 100 walks with +-10 % link masses, +-2 kg (10 %) on the 20 kg torso and its centre of
# mass shifted up to 2 cm along each axis; the controller keeps the nominal model.
#   loco-drake campaign random --spec walk_mass_errors.yaml --out mass-errors
experiment: walk
scenario: flat
samples: 100
seed: 2026
settings:
  footsteps.num_steps: 10
distributions:
  errors.mass_scale: {kind: uniform, low: 0.9, high: 1.1}
  errors.torso_mass: {kind: uniform, low: -2.0, high: 2.0}
  errors.torso_com_offset: {kind: uniform, low: -0.02, high: 0.02}
