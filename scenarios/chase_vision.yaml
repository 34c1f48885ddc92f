description: "The headline: the dynamic Husky tracks a randomly manoeuvring red ball with its pan camera alone (PN, N = 3)"
# Skid-steer base on wheel motors, LOS from colour-blob tracking in the onboard camera
# (320 x 240, 60° horizontal field of view, 15 frames/s), no ground truth in the loop.
seed: 3
world:
  capture_radius: 0.5
  duration: 120.0
robot:
  x: 0.0
  y: 0.0
  yaw: 0.0
  speed: 1.0
  actuation: dynamic
goal:
  x: 14.0
  y: 8.0
  color: [1.0, 0.0, 0.0]
  motion: {type: random, heading: pi/2, speed: 0.5, min_turn_radius: 5.0, mean_segment: 4.0}
guidance:
  law: pn
  N: 3.0
  c: 0.0
perception:
  mode: vision
camera:
  width: 320
  height: 240
  hfov: 60deg
  rate_hz: 15
