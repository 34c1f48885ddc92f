description: "Ex. 6: moving goal from G0(20, 20), robot from R0(0, 0), nominal N = 3, c = 0; an obstacle on the path forces a detour, left with N = 1.5 or right with N = 6 (the paper's Fig. 11, 12)"
# The paper gives no obstacle position or goal path; the obstacle sits on the nominal N = 3
# path, 12 s into it. Case 1: the goal moves along +x; case 2: along −28.6° (heading −0.5).
# At the detour point P the switch keeps the heading continuous by (42).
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
  motion: {type: line, heading: 0.0, speed: 0.5}
guidance:
  law: pn
  N: 3.0
  c: 0.0
avoidance:
  n_left: 1.5
  n_right: 6.0
obstacles:
  - {type: cylinder, x: 0.2, y: 11.6, radius: 0.8, height: 1.5}
experiment:
  title: "Ex. 6: obstacle on the path, detour left (N = 1.5) or right (N = 6)"
  variants:
    - {label: "case 1, left", set: {avoidance.side: left}}
    - {label: "case 1, right", set: {avoidance.side: right}}
    - {label: "case 2, left", set: {avoidance.side: left, goal.motion.heading: -0.5, obstacles.0.x: 1.2, obstacles.0.y: 11.0}}
    - {label: "case 2, right", set: {avoidance.side: right, goal.motion.heading: -0.5, obstacles.0.x: 1.2, obstacles.0.y: 11.0}}
