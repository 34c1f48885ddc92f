description: "Heading regulation (32): the robot starts facing +x, turns in place until θR = Nσ + c with c = π/4, then runs PN (N = 3)"
world:
  capture_radius: 0.1
  duration: 120.0
robot:
  x: 0.0
  y: 0.0
  yaw: 0.0
  speed: 1.0
goal:
  x: 20.0
  y: 20.0
  motion: {type: stationary}
guidance:
  law: pn
  N: 3.0
  c: pi/4
