description: "A small, quick suite for tests: oracle and vision, two N, two seeds (8 short episodes, the goal 4.5 m away)"
seeds: 2
set: {world.duration: 10.0, goal.x: 4.0, goal.y: 2.0, goal.motion.speed: 0.25}
blocks:
  - name: chase
    base: chase_vision
    factors:
      perception.mode: [oracle, vision]
      guidance.N: [2.0, 3.0]
