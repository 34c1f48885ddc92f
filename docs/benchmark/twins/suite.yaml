description: >-
  The benchmark's ambiguous split (a ball identical to the goal within 2.5 m of it from
  t = 0) on 50 seeds (1000-1049), under the realistic camera: pbtrack's tracker with
  perception.twins (opt-in), as it ships, and without association. At 20 seeds a 95 %
  interval spans about 35 points, too wide to tell such rows apart.
seeds: 50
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
        twins: {perception.twins: true}
        default: {}
        no_association: {perception.association: false}
