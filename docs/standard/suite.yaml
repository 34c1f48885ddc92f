description: >-
  The headline comparison: vision against oracle, dynamic against kinematic, PN with N = 3
  and 5 against pure pursuit (N = 1), three goal manoeuvres in the open, and a random
  obstacle field; 5 seeds per cell, each with its own start in the open (200 episodes)
seeds: 5
blocks:
  - name: open
    base: chase_vision
    set: {world.duration: 90.0}
    per_seed:  # each seed its own start: no two episodes of a cell are the same run
      robot.yaw: {uniform: [-0.5, 0.5]}
      goal.x: {uniform: [11.0, 17.0]}
      goal.y: {uniform: [5.0, 11.0]}
    factors:
      perception.mode: [oracle, vision]
      robot.actuation: [kinematic, dynamic]
      guidance.N: [1.0, 3.0, 5.0]
      manoeuvre:
        line: {goal.motion: {type: line, heading: pi/2, speed: 0.5}}
        zigzag: {goal.motion: {type: zigzag, heading: pi/2, speed: 0.5, amplitude: 1.5, period: 12.0}}
        random: {goal.motion: {type: random, heading: pi/2, speed: 0.5, min_turn_radius: 5.0, mean_segment: 4.0}}
  - name: clutter
    base: clutter_random
    factors:
      perception.mode: [oracle, vision]
      robot.actuation: [kinematic, dynamic]
