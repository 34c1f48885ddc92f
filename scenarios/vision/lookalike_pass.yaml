description: "Vision with a look-alike: the goal passes in front of a pillar of its own colour, one blob in the image; the tracker splits it by depth and keeps the goal"
# The realistic camera (noise, JPEG, lens, latency, depth noise). Between t = 7.3 and
# 10.3 s the ball's image lies on the pillar's: one red blob, elongated and filling its box.
# With perception.association (the default) its two depth classes are split and the ball's
# part is taken; without it the blob fails the ball's shape and the filter coasts.
world: {capture_radius: 0.5, duration: 40.0}
robot: {x: 0.0, y: 0.0, yaw: aligned, speed: 0.6, actuation: dynamic}
goal:
  x: 10.0
  y: -4.0
  motion: {type: line, heading: pi/2, speed: 0.5}
guidance: {law: pn, N: 3.0, c: 0.0}
perception: {mode: vision}
camera: {preset: realistic}
obstacles:
  - {type: cylinder, x: 13.0, y: 1.0, radius: 0.6, height: 2.0, color: [1.0, 0.0, 0.0]}
