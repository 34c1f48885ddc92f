description: >-
  camera.render_window off against on: capture, LOS accuracy, detection, collisions and cost,
  on the headline chase with a randomly manoeuvring goal (20 seeds) and on 50 random obstacle
  fields (dynamic + vision). A line or zigzag goal would be one run per cell: its seed
  changes nothing there.
blocks:
  - name: open
    base: chase_vision
    seeds: 20
    set:
      world.duration: 90.0
      goal.motion: {type: random, heading: pi/2, speed: 0.5, min_turn_radius: 5.0, mean_segment: 4.0}
    factors:
      camera.render_window: [false, true]
  - name: clutter
    base: clutter_random
    seeds: 50
    set: {robot.actuation: dynamic, perception.mode: vision}
    factors:
      camera.render_window: [false, true]
