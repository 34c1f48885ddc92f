description: "A small suite for comparing policies through pbtrack/Track-v0: a chase in the open (oracle and vision) and one through a random obstacle field, 3 seeds each, short"
seeds: 3
blocks:
  - name: chase
    base: chase_vision
    set: {world.duration: 20.0, goal.x: 6.0, goal.y: 3.0}
    factors:
      perception.mode: [oracle, vision]
  - name: clutter
    base: clutter_random
    set: {world.duration: 30.0, goal.x: 9.0, goal.y: 7.0, obstacle_field.x: [2.0, 12.0], obstacle_field.y: [-4.0, 10.0], obstacle_field.count: 5}
