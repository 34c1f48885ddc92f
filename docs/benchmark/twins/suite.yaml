description: >-
  perception.twins off, on the benchmark's ambiguous split (a ball identical to the goal
  within 2.5 m of it from t = 0) and its 40 seeds (1000-1039), under the realistic camera:
  the ablation of the default tracker's twin handling, paired seed by seed with the
  benchmark's default row (docs/benchmark/baselines).
seeds: 40
first_seed: 1000
set:
  camera.preset: realistic
  world.duration: 60.0
per_seed:
  robot.yaw: {uniform: [-0.5, 0.5]}
  goal.x: {uniform: [11.0, 17.0]}
  goal.y: {uniform: [5.0, 11.0]}
  goal.motion.heading: {uniform: [0.0, 3.14159]}
blocks:
  - name: ambiguous
    base: chase_vision
    set:
      world.decoys: {count: 1, around: goal, x: [-2.5, 2.5], y: [-2.5, 2.5], keep_clear: 1.0}
    factors:
      tracker:
        twins_off: {perception.twins: false}
