description: "A goal zigzagging (1.5 m either side of its course, 12 s period, 0.64 m/s) across the robot's front; PN N = 4"
world:
  capture_radius: 0.5
  duration: 120.0
robot:
  x: 0.0
  y: 0.0
  yaw: aligned
  speed: 1.0
goal:
  x: 18.0
  y: -6.0
  motion: {type: zigzag, heading: pi/2, speed: 0.4, amplitude: 1.5, period: 12.0}
guidance:
  law: pn
  N: 4.0
  c: 0.0
