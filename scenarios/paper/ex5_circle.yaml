description: "Ex. 5: goal moving on a circle, several N and c (the paper's Fig. 10)"
# The paper gives no circle; this one has radius 5 m about (15, 20), run counter-clockwise
# at 0.5 m/s: the goal's turning radius (5 m) exceeds the robot's, as assumption A2 asks.
world:
  capture_radius: 0.5
  duration: 150.0
robot:
  x: 0.0
  y: 0.0
  yaw: aligned
  speed: 1.0
goal:
  x: 20.0
  y: 20.0
  motion: {type: circle, center: [15.0, 20.0], speed: 0.5}
guidance:
  law: pn
  N: 3.0
  c: 0.0
experiment:
  title: "Ex. 5: goal moving on a circle, several N and c"
  variants:
    - {label: "N = 2, c = 0", set: {guidance.N: 2.0, guidance.c: 0.0}}
    - {label: "N = 3, c = 0", set: {guidance.N: 3.0, guidance.c: 0.0}}
    - {label: "N = 4, c = 0", set: {guidance.N: 4.0, guidance.c: 0.0}}
    - {label: "N = 6, c = 0", set: {guidance.N: 6.0, guidance.c: 0.0}}
    - {label: "N = 3, c = π/4", set: {guidance.N: 3.0, guidance.c: pi/4}}
    - {label: "N = 3, c = −π/4", set: {guidance.N: 3.0, guidance.c: -pi/4}}
