description: >-
  The benchmark: embodied visual tracking in four splits, under the realistic camera, each
  seed with its own start (robot heading, goal position and heading) and 60 s to catch the
  goal. single: the goal alone. distracted: 4 pillars and 2 moving balls of the goal's
  colour. ambiguous: a ball identical to the goal beside it from t = 0 (the goal is the one
  the scenario designates), on 40 seeds (its rows' rates lie closest, and at 20 seeds a
  95 % interval spans about 35 points). occluded: 10 grey pillars the goal passes behind. The rows
  (the `tracker` factor) are the baselines; `pbtrack eval benchmark --detector X --law Y`
  scores one of one's own in their place.
seeds: 20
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
  - name: single
    base: chase_vision
    factors: {tracker: &trackers {
      default: {},
      no_association: {perception.association: false},
      threshold: {perception.detector: threshold},
      pure_pursuit: {guidance.law: pure_pursuit}}}
  - name: distracted
    base: chase_vision
    set:
      world.distractors: {count: 4, x: [3.0, 26.0], y: [-4.0, 26.0]}
      world.decoys: {count: 2, x: [3.0, 26.0], y: [-4.0, 26.0]}
    factors: {tracker: *trackers}
  - name: ambiguous
    base: chase_vision
    seeds: 40
    set:
      world.decoys: {count: 1, around: goal, x: [-2.5, 2.5], y: [-2.5, 2.5], keep_clear: 1.0}
    factors: {tracker: *trackers}
  - name: occluded
    base: chase_vision
    set:
      obstacle_field: {count: 10, x: [3.0, 26.0], y: [-4.0, 26.0], min_size: 0.4, max_size: 1.0, keep_clear: 3.0, spacing: 1.5}
    factors: {tracker: *trackers}
