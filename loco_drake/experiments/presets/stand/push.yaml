description: standing balance with a 0.1 s torso push of 200 N forward at 1 s
push:
  force: 200.0
