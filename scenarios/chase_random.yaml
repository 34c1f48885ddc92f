description: "A goal manoeuvring at random (seeded turns, 5 m minimum radius); PN N = 3 after heading regulation"
# The robot starts facing +x and first regulates its heading to θR = Nσ + c with c = 0 (32).
seed: 7
world:
  capture_radius: 0.5
  duration: 120.0
robot:
  x: 0.0
  y: 0.0
  yaw: 0.0
  speed: 1.0
goal:
  x: 15.0
  y: 10.0
  motion: {type: random, heading: pi/2, speed: 0.5, min_turn_radius: 5.0, mean_segment: 4.0}
guidance:
  law: pn
  N: 3.0
  c: 0.0
