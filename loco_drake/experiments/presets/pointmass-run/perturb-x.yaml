description: "Fig. 6.10: -50 N along x from 4 s to 8 s"
forces:
  - {start: 4.0, end: 8.0, force: [-50.0, 0.0, 0.0]}
