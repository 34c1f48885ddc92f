description: "A goal that jinks: it runs from the robot and turns hard across the line of sight whenever the robot closes within 4 m (PN, N = 3; kinematic robot, oracle)"
# The evader moves at 0.7 of the robot's speed, turning at up to 3 rad/s; each jink lasts
# 1.5 s, to a side drawn from the seed. Pure pursuit (N = 1) ends up chasing its tail.
world: {capture_radius: 0.5, duration: 60.0}
robot: {x: 0.0, y: 0.0, yaw: aligned, speed: 1.0}
goal:
  x: 10.0
  y: 6.0
  motion: {type: jink, speed: 0.7, distance: 4.0, duration: 1.5, max_turn_rate: 3.0}
guidance: {law: pn, N: 3.0, c: 0.0}
