description: "Vision version of Ex. 5: goal moving on a circle, N = 3: PN on the camera's LOS estimate, dynamic robot"
# As the paper's experiment, but the robot is the dynamic skid-steer base and the LOS comes
# from its camera. The capture radius is 0.5 m: the ball is 0.25 m in radius.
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
  actuation: dynamic
goal:
  x: 20.0
  y: 20.0
  motion: {type: circle, center: [15.0, 20.0], speed: 0.5}
guidance:
  law: pn
  N: 3.0
  c: 0.0
perception:
  mode: vision
