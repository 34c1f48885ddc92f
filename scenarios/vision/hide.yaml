description: "Vision against a goal that hides: it runs to put the nearest pillar between itself and the robot, so the robot loses it, searches and reacquires (PN, N = 3)"
world: {capture_radius: 0.5, duration: 90.0}
robot: {x: 0.0, y: 0.0, yaw: aligned, speed: 1.0, actuation: dynamic}
goal:
  x: 10.0
  y: 4.0
  motion: {type: hide, speed: 0.6, margin: 0.8, hold: 3.0}
guidance: {law: pn, N: 3.0, c: 0.0}
perception: {mode: vision}
obstacles:
  - {type: cylinder, x: 14.0, y: 9.0, radius: 0.8, height: 2.0}
  - {type: cylinder, x: 6.0, y: 14.0, radius: 0.8, height: 2.0}
  - {type: cylinder, x: 20.0, y: 2.0, radius: 0.8, height: 2.0}
