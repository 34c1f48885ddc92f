description: "Vision: a goal manoeuvring at random (seed 11); dynamic robot, PN in rate form on σ̂̇, N = 3"
seed: 11
world: {capture_radius: 0.5, duration: 120.0}
robot: {x: 0.0, y: 0.0, yaw: 0.0, speed: 1.0, actuation: dynamic}
goal:
  x: -10.0
  y: 12.0
  motion: {type: random, heading: 0.0, speed: 0.5, min_turn_radius: 5.0, mean_segment: 4.0}
guidance: {law: pn_rate, N: 3.0, c: 0.0}
perception: {mode: vision}
