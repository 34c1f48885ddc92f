description: "A goal weaving sinusoidally (1.5 m amplitude, 20 s period, top speed 0.62 m/s) away from the robot; PN in rate form, N = 3"
world:
  capture_radius: 0.5
  duration: 150.0
robot:
  x: 0.0
  y: 0.0
  yaw: aligned
  speed: 1.0
goal:
  x: 10.0
  y: 10.0
  motion: {type: sinusoid, heading: 0.0, speed: 0.4, amplitude: 1.5, period: 20.0}
guidance:
  law: pn_rate
  N: 3.0
  c: 0.0
