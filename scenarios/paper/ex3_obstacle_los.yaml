description: "Ex. 3: stationary goal at (20, 20), an obstacle on the LOS; N chosen in advance by (33) to pass point A (left) or B (right) (the paper's Fig. 8)"
# The paper names A(5.9, 15) and A(−11.85, 15) for N = 3 with c = 0 and c = π/4, but its
# figure is lost and those points do not satisfy (31) with those N and c. Here A and B lie
# 2.6 m either side of the obstacle's centre, square to the LOS, and (33) gives N = 1.38
# (A) and N = 7.48 (B) with c = 0. The avoidance mode is off: (33) alone must clear it.
# The obstacle is 0.5 m high, so that the camera (0.68 m up) sees the ball over it.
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
  motion: {type: stationary}
guidance:
  law: pn
  c: 0.0
  through_point: [8.16, 11.84]
avoidance:
  enabled: false
obstacles:
  - {type: cylinder, x: 10.0, y: 10.0, radius: 1.0, height: 0.5}
experiment:
  title: "Ex. 3: an obstacle on the LOS, N chosen by (33) to pass beside it"
  variants:
    - {label: "through A (left)", set: {guidance.through_point: [8.16, 11.84]}}
    - {label: "through B (right)", set: {guidance.through_point: [11.84, 8.16]}}
