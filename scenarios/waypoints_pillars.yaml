description: "A goal touring waypoints past a pillar and a box, which the robot passes clear of without needing avoidance; pure pursuit, N = 1"
world:
  capture_radius: 0.5
  duration: 120.0
robot:
  x: 0.0
  y: 0.0
  yaw: aligned
  speed: 1.0
goal:
  x: 12.0
  y: 0.0
  motion:
    type: waypoints
    points: [[12.0, 12.0], [0.0, 12.0], [0.0, 24.0]]
    speed: 0.5
guidance:
  law: pn
  N: 1.0
  c: 0.0
obstacles:
  - {type: cylinder, x: 16.0, y: 6.0, radius: 0.6, height: 1.5}
  - {type: box, x: -4.0, y: 8.0, size: [1.0, 2.0, 1.0], yaw: 30deg}
