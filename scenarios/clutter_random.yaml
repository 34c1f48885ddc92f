description: "A random field of 14 cylinders and boxes drawn from the seed, a goal manoeuvring through it; dynamic robot, vision and lidar"
seed: 1
world: {capture_radius: 0.5, duration: 150.0}
robot: {x: 0.0, y: 0.0, yaw: 0.0, speed: 1.0, actuation: dynamic}
goal:
  x: 18.0
  y: 14.0
  motion: {type: random, heading: 0.0, speed: 0.4, min_turn_radius: 5.0, mean_segment: 4.0}
guidance: {law: pn, N: 3.0, c: 0.0}
perception: {mode: vision}
obstacle_field:
  count: 14
  x: [2.0, 20.0]
  y: [-4.0, 16.0]
  min_size: 0.3
  max_size: 0.9
  keep_clear: 3.0
  spacing: 2.5
