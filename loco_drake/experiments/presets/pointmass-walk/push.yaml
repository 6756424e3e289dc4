description: flat ground, lateral and vertical 1 m/s pushes
pushes:
  - {time: 2.75, delta_v: [0.0, 1.0, 0.0]}
  - {time: 3.75, delta_v: [0.0, 0.0, -1.0]}
