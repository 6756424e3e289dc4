description: "Fig. 6.10: -50 N along z from 4 s to 8 s"
forces:
  - {start: 4.0, end: 8.0, force: [0.0, 0.0, -50.0]}
