description: >-
  Training frames for examples/learned_detector: chase_vision under the realistic camera with
  same-hue pillars and moving look-alikes, on seeds apart from the benchmark's (0-5 here,
  1000 on there), 30 s each.
seeds: 6
set:
  camera.preset: realistic
  world.duration: 30.0
  world.distractors: {count: 4, x: [3.0, 26.0], y: [-4.0, 26.0]}
  world.decoys: {count: 2, x: [3.0, 26.0], y: [-4.0, 26.0]}
per_seed:
  robot.yaw: {uniform: [-0.5, 0.5]}
  goal.x: {uniform: [11.0, 17.0]}
  goal.y: {uniform: [5.0, 11.0]}
  goal.motion.heading: {uniform: [0.0, 3.14159]}
blocks:
  - name: train
    base: chase_vision
