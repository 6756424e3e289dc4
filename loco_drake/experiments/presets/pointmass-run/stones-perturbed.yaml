description: "Fig. 6.11: stepping stones with a 3 N lateral force 3-6 s"
course: stones
speed: 1.5
duration: 10.0
lateral_force: 3.0
