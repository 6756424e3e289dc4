description: bisection for the strongest permanent downward force survived
duration: 6.0
stance_time: 0.16  # the stance time the thesis states for Fig. 6.12
down_force:
  search: true
