description: "Fig. 6.7: sharp turns with leg cross-over avoidance"
speed: 1.5
crossover_clearance: 0.05
duration: 10.0
yaw_rate_points:
  - [2.0, 1.5]
  - [4.0, 0.0]
  - [5.0, -1.5]
  - [7.0, 0.0]
