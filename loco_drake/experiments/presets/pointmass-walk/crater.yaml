description: "§5.4.1: crater terrain, 10 % lateral force, two 1 m/s pushes"
terrain: crater
num_steps: 22
forces:
  - {start: 2.25, end: 6.75, force: [0.0, 58.86, 0.0]}
pushes:
  - {time: 2.75, delta_v: [0.0, 1.0, 0.0]}
  - {time: 3.75, delta_v: [0.0, 0.0, -1.0]}
