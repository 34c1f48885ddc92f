description: "Vision with occlusion: the goal passes behind a pillar; the filter coasts, the robot searches, then reacquires"
world: {capture_radius: 0.5, duration: 150.0}
robot: {x: 0.0, y: 0.0, yaw: aligned, speed: 1.0, actuation: dynamic}
goal:
  x: 16.0
  y: 14.0
  motion: {type: line, heading: -pi/2, speed: 0.5}
guidance: {law: pn, N: 3.0, c: 0.0}
perception: {mode: vision}
obstacles:
  - {type: cylinder, x: 11.0, y: 7.0, radius: 0.8, height: 2.0}
