description: "Ex. 2: stationary goal at (20, 20), N = 3, six values of c (the paper's Fig. 7)"
# Left detours for c = π/3, π/4, π/5 and right detours for c = 5π/6, 3π/4, 2π/3. The robot
# starts aligned with θR(t0) = Nσ(t0) + c, so each run starts PN at once.
world:
  capture_radius: 0.1
  duration: 150.0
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
  c: pi/4
experiment:
  title: "Ex. 2: stationary goal, N = 3, several c"
  variants:
    - {label: "c = π/3", set: {guidance.c: pi/3}}
    - {label: "c = π/4", set: {guidance.c: pi/4}}
    - {label: "c = π/5", set: {guidance.c: pi/5}}
    - {label: "c = 5π/6", set: {guidance.c: 5*pi/6}}
    - {label: "c = 3π/4", set: {guidance.c: 3*pi/4}}
    - {label: "c = 2π/3", set: {guidance.c: 2*pi/3}}
