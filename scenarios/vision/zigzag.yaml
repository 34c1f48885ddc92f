description: "Vision: a goal zigzagging across the robot's front (1.5 m legs, 12 s period); dynamic robot, PN N = 4"
world: {capture_radius: 0.5, duration: 120.0}
robot: {x: 0.0, y: 0.0, yaw: aligned, speed: 1.0, actuation: dynamic}
goal:
  x: 18.0
  y: -6.0
  motion: {type: zigzag, heading: pi/2, speed: 0.4, amplitude: 1.5, period: 12.0}
guidance: {law: pn, N: 4.0, c: 0.0}
perception: {mode: vision}
