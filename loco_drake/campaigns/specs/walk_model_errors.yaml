# Every model and world error at once: masses, torso mass and CoM, friction, floor height
# and tilt, a controller delay of 0-2 control periods and noise on the measured state.
#   loco-drake campaign random --spec walk_model_errors.yaml --out model-errors
experiment: walk
scenario: flat
samples: 100
seed: 2027
settings:
  footsteps.num_steps: 10
distributions:
  errors.mass_scale: {kind: uniform, low: 0.9, high: 1.1}
  errors.torso_mass: {kind: uniform, low: -2.0, high: 2.0}
  errors.torso_com_offset: {kind: uniform, low: -0.02, high: 0.02}
  errors.friction: {kind: uniform, low: 0.5, high: 1.0}
  errors.floor_height: {kind: uniform, low: -0.01, high: 0.01}
  errors.floor_tilt: {kind: uniform, low: -1.0, high: 1.0}
  errors.controller_delay_steps: {kind: choice, values: [0, 1, 2]}
  errors.state_noise.position_std: {kind: uniform, low: 0.0, high: 0.0005}
  errors.state_noise.velocity_std: {kind: uniform, low: 0.0, high: 0.005}
