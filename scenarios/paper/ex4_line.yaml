description: "Ex. 4: goal moving in a straight line parallel to the y-axis, N = 3 and N = 6 (the paper's Fig. 9)"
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
goal:
  x: 20.0
  y: 20.0
  motion: {type: line, heading: pi/2, speed: 0.5}
guidance:
  law: pn
  N: 3.0
  c: 0.0
experiment:
  title: "Ex. 4: goal moving in a straight line, N = 3 and N = 6"
  variants:
    - {label: "N = 3", set: {guidance.N: 3.0}}
    - {label: "N = 6", set: {guidance.N: 6.0}}
