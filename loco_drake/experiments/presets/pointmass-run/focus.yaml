description: "Fig. 6.12: unprojected forces, from rest to 2 m/s"
project_to_leg: false
start_speed: 0.0
ramp_time: 2.0
duration: 6.0
stance_time: 0.16  # the stance time the thesis states for Fig. 6.12
