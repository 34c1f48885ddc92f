description: >-
  Goals that run from the robot. Capture rate against the evader's speed ratio u / v for
  pure pursuit and PN (N = 3, 5) against a jinking evader (kinematic robot, oracle); each
  built-in evader at u / v = 0.7 under the same laws; and the hiding goal under vision
  among pillars (searches and reacquisitions). Each seed its own start and heading.
seeds: 10
first_seed: 1000
blocks:
  - name: jink_speed
    base: evade_jink
    per_seed:
      goal.x: {uniform: [6.0, 14.0]}
      goal.y: {uniform: [-8.0, 8.0]}
      goal.motion.heading: {uniform: [-3.14159, 3.14159]}
    factors:
      law:
        pure pursuit: {guidance.law: pure_pursuit}
        PN N=3: {guidance.law: pn, guidance.N: 3.0}
        PN N=5: {guidance.law: pn, guidance.N: 5.0}
      speed_ratio:
        "0.5": {goal.motion.speed: 0.5}
        "0.7": {goal.motion.speed: 0.7}
        "0.8": {goal.motion.speed: 0.8}
        "0.9": {goal.motion.speed: 0.9}
        "1.0": {goal.motion.speed: 1.0}
        "1.1": {goal.motion.speed: 1.1}
  - name: evaders
    base: evade_jink
    per_seed:
      goal.x: {uniform: [6.0, 14.0]}
      goal.y: {uniform: [-8.0, 8.0]}
    factors:
      law:
        pure pursuit: {guidance.law: pure_pursuit}
        PN N=3: {guidance.law: pn, guidance.N: 3.0}
        PN N=5: {guidance.law: pn, guidance.N: 5.0}
      evader:
        flee: {goal.motion: {type: flee, speed: 0.7}}
        flee_when_close: {goal.motion: {type: flee_when_close, distance: 5.0, speed: 0.7,
                                        base: {type: line, heading: pi/2, speed: 0.5}}}
        jink: {goal.motion: {type: jink, speed: 0.7, distance: 4.0, duration: 1.5}}
  - name: hide_vision
    base: vision/hide
    set: {camera.width: 160, camera.height: 120, world.duration: 60.0}
    per_seed:
      goal.x: {uniform: [8.0, 12.0]}
      goal.y: {uniform: [2.0, 6.0]}
    factors:
      law:
        pure pursuit: {guidance.law: pure_pursuit}
        PN N=3: {guidance.law: pn, guidance.N: 3.0}
