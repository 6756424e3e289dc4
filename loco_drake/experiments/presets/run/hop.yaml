description: running in place (hopping from foot to foot)
joystick:
  speed: 0.0
duration: 4.0
