description: speed ramp from rest to 2 m/s on flat ground, then steady
