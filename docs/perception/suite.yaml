description: >-
  Where vision-driven tracking breaks: from chase_vision, one camera or world factor at a
  time over levels of increasing difficulty, 5 seeds per level, each seed with its own start
  (robot heading, goal position) and sensor noise; 60 s per episode (150 s in the range block)
seeds: 5
set: {world.duration: 60.0}
blocks:
  - name: noise
    base: chase_vision
    per_seed: &start
      robot.yaw: {uniform: [-0.5, 0.5]}
      goal.x: {uniform: [11.0, 17.0]}
      goal.y: {uniform: [5.0, 11.0]}
    factors:
      noise:
        none: {}
        typical: {camera.noise: {shot: 0.02, read: 0.005}}
        high: {camera.noise: {shot: 0.1, read: 0.03}}
        extreme: {camera.noise: {shot: 0.3, read: 0.1}}
  - name: exposure
    base: chase_vision
    per_seed: *start
    factors: {camera.exposure: [0.0, 0.01, 0.03, 0.06]}
  - name: latency
    base: chase_vision
    per_seed: *start
    factors: {camera.latency: [0.0, 0.1, 0.3, 0.6]}
  - name: drop_rate
    base: chase_vision
    per_seed: *start
    factors: {camera.drop_rate: [0.0, 0.5, 0.8, 0.95]}
  - name: distortion
    base: chase_vision
    per_seed: *start
    factors:
      lens:
        pinhole: {}
        mild: {camera.distortion: [-0.1, 0.02, 0.0, 0.0, 0.0]}
        strong: {camera.distortion: [-0.3, 0.1, 0.0, 0.0, 0.0]}
        strong_uncalibrated: {camera.distortion: [-0.3, 0.1, 0.0, 0.0, 0.0], perception.undistort: false}
  - name: resolution
    base: chase_vision
    per_seed: *start
    factors:
      resolution:
        320x240: {}
        160x120: {camera.width: 160, camera.height: 120}
        80x60: {camera.width: 80, camera.height: 60}
        40x30: {camera.width: 40, camera.height: 30}
  - name: field_of_view
    base: chase_vision
    per_seed: *start
    factors:
      hfov:
        60deg: {}
        40deg: {camera.hfov: 40deg}
        20deg: {camera.hfov: 20deg}
        20deg_fixed_head: {camera.hfov: 20deg, camera.tilt_rate: 0.0}
  - name: range
    base: chase_vision
    set: {world.duration: 150.0}  # time enough to close from 50 m at 0.5 m/s
    per_seed:
      robot.yaw: {uniform: [-0.5, 0.5]}
    factors:
      start_range:
        10m: {goal.x: 8.66, goal.y: 5.0}
        20m: {goal.x: 17.32, goal.y: 10.0}
        35m: {goal.x: 30.31, goal.y: 17.5}
        50m: {goal.x: 43.3, goal.y: 25.0}
  - name: range_source
    base: chase_vision
    per_seed: *start
    factors:
      range_from:
        depth: {}
        depth_noisy: {camera.depth_noise: 0.01}
        size: {perception.range: size}
        size_noisy_image: {perception.range: size, camera.noise: {shot: 0.1, read: 0.03}}
  - name: lighting
    base: chase_vision
    per_seed: *start
    factors:
      light:
        default: {}
        low_sun: {world.lighting: {direction: [-1.0, 0.3, 0.25], ambient: 0.25, diffuse: 0.6}}
        dark: {world.lighting: {ambient: 0.12, diffuse: 0.12}}
        night: {world.lighting: {ambient: 0.03, diffuse: 0.03}}  # beyond auto-exposure's 16×
  - name: distractors
    base: chase_vision
    per_seed: *start
    factors:
      same_hue_pillars:
        none: {}
        "2": {world.distractors: {count: 2, x: [3.0, 26.0], y: [-4.0, 26.0]}}
        "4": {world.distractors: {count: 4, x: [3.0, 26.0], y: [-4.0, 26.0]}}
        "8": {world.distractors: {count: 8, x: [3.0, 26.0], y: [-4.0, 26.0]}}
