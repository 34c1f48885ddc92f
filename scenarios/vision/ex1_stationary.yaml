description: "Vision version of Ex. 1: stationary goal at (20, 20), robot at the origin, c = 0, N = 3: PN on the camera's LOS estimate, dynamic robot"
# As the paper's experiment, but the robot is the dynamic skid-steer base and the LOS comes
# from its camera. The capture radius is 0.5 m: the ball is 0.25 m in radius.
# The robot starts aligned, θR(t0) = Nσ(t0) + c, as the paper assumes.
world:
  capture_radius: 0.5
  duration: 120.0
robot:
  x: 0.0
  y: 0.0
  yaw: aligned
  speed: 1.0
  actuation: dynamic
goal:
  x: 20.0
  y: 20.0
  motion: {type: stationary}
guidance:
  law: pn
  N: 3.0
  c: 0.0
perception:
  mode: vision
