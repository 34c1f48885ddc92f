description: "Ex. 1: stationary goal at (20, 20), robot at the origin, c = 0; N = 3 (`pbtrack paper` flies each of N = 2 … 7, the paper's Fig. 6)"
# The paper's robot is a point that reaches the goal as r → 0; a 10 cm capture radius keeps
# the final LOS angle within a fraction of a degree of its limit. The robot starts aligned,
# θR(t0) = Nσ(t0) + c, as the paper assumes, so no heading regulation is needed.
world:
  capture_radius: 0.1
  duration: 120.0
robot:
  x: 0.0
  y: 0.0
  yaw: aligned
  speed: 1.0
goal:
  x: 20.0
  y: 20.0
  motion: {type: stationary}
guidance:
  law: pn
  N: 3.0
  c: 0.0
experiment:
  title: "Ex. 1: stationary goal, c = 0, several N"
  variants:
    - {label: "N = 2", set: {guidance.N: 2.0}}
    - {label: "N = 3", set: {guidance.N: 3.0}}
    - {label: "N = 4", set: {guidance.N: 4.0}}
    - {label: "N = 5.5", set: {guidance.N: 5.5}}
    - {label: "N = 6", set: {guidance.N: 6.0}}
    - {label: "N = 7", set: {guidance.N: 7.0}}
