description: >-
  The defaults under a realistic camera: chase_vision with camera.preset realistic and
  world.appearance randomize (a lighting, a ground and same-hue pillars drawn per seed) on
  seeds 100-109, never tuned on, with today's defaults and with the tracker as it was before
  they changed (no consistency gate, depth from the whole blob, a fixed head, no
  auto-exposure)
first_seed: 100
seeds: 10
blocks:
  - name: realistic
    base: chase_vision
    set: {camera.preset: realistic, world.appearance: randomize}
    factors:
      tracker:
        defaults: {}
        before:
          perception.consistency_gate: false
          perception.depth_from: blob
          camera.tilt_rate: 0.0
          camera.auto_exposure: false
