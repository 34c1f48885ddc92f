"""Every random stream of a run, by name: a draw of kind K for seed s comes from
``numpy.random.default_rng([s, K])`` (the goal's manoeuvres from ``default_rng(s)``), so
that turning one source of randomness on or off leaves every other's draws as they were."""

GOAL = None
"""The goal's random manoeuvres: ``default_rng(seed)`` itself."""
LIDAR = 1
"""The lidar's range noise."""
OBSTACLE_FIELD = 2
"""A random obstacle field's placement."""
IMAGE_NOISE = 3
"""The camera's sensor noise (a field drawn once, offset per frame: ``[seed, 3, tick]``)."""
FRAME_DELIVERY = 4
"""A frame's jitter and drop, per frame: ``[seed, 4, tick]``."""
DEPTH_NOISE = 5
"""The depth image's noise (as ``IMAGE_NOISE``)."""
SUITE_STARTS = 7
"""A suite's per-seed draws (``per_seed``: each seed's own start)."""
ODOMETRY = 8
"""The odometry's encoder and gyro errors."""
DISTRACTORS = 9
"""The same-hue distractors' placement."""
APPEARANCE = 10
"""``world.appearance: randomize``'s draws; a random field's colours from
``[seed, 10, FIELD_COLORS]``."""
FIELD_COLORS = 1
"""... the sub-stream of ``APPEARANCE`` for a random field's colours."""
GYM_LIDAR = 11
"""The Gymnasium env's own lidar, where the episode has none (under ``oracle``)."""
DECOYS = 12
"""The decoys' starts and headings; decoy k's own motion draws from ``[seed, 12, k + 1]``."""
