description: "Fig. 6.11: running over 3D stepping stones"
course: stones
speed: 1.5
duration: 10.0
stance_from_flight_plan: true
