description: "Vision version of Ex. 4: goal moving in a straight line parallel to the y-axis, N = 3: PN on the camera's LOS estimate, dynamic robot"
# As the paper's experiment, but the robot is the dynamic skid-steer base and the LOS comes
# from its camera. The capture radius is 0.5 m: the ball is 0.25 m in radius.
# The paper gives no positions or speeds for this example; the goal starts at (20, 20) as in
# Ex. 6 and moves along +y at half the robot's speed (assumption A1).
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
  motion: {type: line, heading: pi/2, speed: 0.5}
guidance:
  law: pn
  N: 3.0
  c: 0.0
perception:
  mode: vision
