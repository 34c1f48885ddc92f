description: "Vision with a distractor: an orange-red box of nearly the goal's hue stands in view beside the goal's path"
# The box's hue (7.5 in OpenCV's 0–180 scale) lies inside the goal's hue band (0 ± 10): the
# detector must reject it by shape and by its disagreement with the tracked position.
world: {capture_radius: 0.5, duration: 120.0}
robot: {x: 0.0, y: 0.0, yaw: aligned, speed: 1.0, actuation: dynamic}
goal:
  x: 16.0
  y: 10.0
  motion: {type: line, heading: pi/2, speed: 0.4}
guidance: {law: pn, N: 3.0, c: 0.0}
# The whole image is searched in every frame (no detection window around the predicted
# blob), so that the box competes with the goal wherever both are in view.
perception: {mode: vision, detection_window: false}
camera: {render_window: false}
obstacles:
  - {type: box, x: 21.0, y: 3.0, size: [1.2, 1.2, 1.2], color: [1.0, 0.25, 0.0]}
