description: "A corridor of pillars (two rows, 4 m apart, with pillars on the middle line) toward a goal moving away"
world: {capture_radius: 0.5, duration: 150.0}
robot: {x: 0.0, y: 0.0, yaw: aligned, speed: 1.0}
goal: {x: 8.0, y: 0.5, motion: {type: line, heading: 0.0, speed: 0.4}}
guidance: {law: pn, N: 3.0, c: 0.0}
obstacles:
  - {type: cylinder, x: 6.0, y: 2.0, radius: 0.35, height: 1.5}
  - {type: cylinder, x: 6.0, y: -2.0, radius: 0.35, height: 1.5}
  - {type: cylinder, x: 12.0, y: 2.0, radius: 0.35, height: 1.5}
  - {type: cylinder, x: 12.0, y: -2.0, radius: 0.35, height: 1.5}
  - {type: cylinder, x: 18.0, y: 2.0, radius: 0.35, height: 1.5}
  - {type: cylinder, x: 18.0, y: -2.0, radius: 0.35, height: 1.5}
  - {type: cylinder, x: 15.0, y: 0.3, radius: 0.4, height: 1.5}
  - {type: cylinder, x: 24.0, y: 2.0, radius: 0.35, height: 1.5}
  - {type: cylinder, x: 24.0, y: -2.0, radius: 0.35, height: 1.5}
