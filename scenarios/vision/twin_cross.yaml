description: "Vision with an identical twin: a ball of the goal's colour and size crosses in front of it, one blob in the image for a second; the tracker follows the twin as a look-alike, coasts while the two are together and keeps the goal"
# The realistic camera (noise, JPEG, lens, latency, depth noise). The goal runs up (+y),
# its twin down, 0.4 m nearer the robot: from t = 5.5 to 6.5 s their images touch (ranges
# 7.7-8.6 m, too near in depth to split). With perception.twins (the default) the goal is
# caught; with twins: false the tracker takes the twin, which it then runs into.
seed: 0
world:
  capture_radius: 0.5
  duration: 40.0
  decoys: {count: 1, x: [11.6, 11.6], y: [3.0, 3.0], motion: {type: line, heading: -pi/2, speed: 0.5}}
robot: {x: 0.0, y: 0.0, yaw: 0.0, speed: 1.0, actuation: dynamic}
goal:
  x: 12.0
  y: -3.0
  motion: {type: line, heading: pi/2, speed: 0.5}
guidance: {law: pn, N: 3.0, c: 0.0}
perception: {mode: vision}
camera: {preset: realistic}
