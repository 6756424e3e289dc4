description: 14 footholds straight ahead on flat ground
