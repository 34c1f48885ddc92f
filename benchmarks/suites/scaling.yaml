description: "Episodes per minute against workers: short chases, half under vision (the costly half)"
seeds: 24
set: {world.duration: 10.0, goal.x: 4.0, goal.y: 2.0, goal.motion.speed: 0.25}
blocks:
  - name: chase
    base: chase_vision
    factors:
      perception.mode: [oracle, vision]
      guidance.N: [2.0, 3.0]
