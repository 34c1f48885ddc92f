description: "A low wall (8 m long, 0.5 m high: the camera sees over it, the robot cannot pass) stands across the line of sight to a stationary goal: the robot must go around it"
world: {capture_radius: 0.5, duration: 120.0}
robot: {x: 0.0, y: 0.0, yaw: aligned, speed: 1.0}
goal: {x: 20.0, y: 0.0, motion: {type: stationary}}
guidance: {law: pn, N: 3.0, c: 0.0}
obstacles:
  - {type: box, x: 10.0, y: 0.5, size: [0.4, 8.0, 0.5]}
