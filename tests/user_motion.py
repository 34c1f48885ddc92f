"""Users' goal motions for the tests."""

import math
import os


class Line:
    """The built-in ``line`` motion, written again."""

    def __init__(self, start, heading, speed):
        self.start, self.heading, self.speed = start, heading, speed

    def state(self, t):
        distance = self.speed * t
        x = self.start[0] + distance * math.cos(self.heading)
        y = self.start[1] + distance * math.sin(self.heading)
        return x, y, self.heading, self.speed


def line(start, rng, heading=0.0, speed=0.5):
    return Line(start, heading, speed)


class Jitter:
    """A line whose heading is drawn once from the episode's generator."""

    def __init__(self, start, rng, speed):
        self.line = Line(start, float(rng.uniform(-math.pi, math.pi)), speed)

    def state(self, t):
        return self.line.state(t)


def jitter(start, rng, speed=0.5):
    return Jitter(start, rng, speed)


def no_state(start, rng):
    return object()


def two_numbers(start, rng):
    class Short:
        def state(self, t):
            return (1.0, 2.0)

    return Short()


def fails_later(start, rng):
    class Later:
        def state(self, t):
            if t > 1.0:
                raise RuntimeError("out of track")
            return (*start, 0.0, 0.0)

    return Later()


def exits_later(start, rng):
    class Exits:
        def state(self, t):
            if t > 1.0:
                raise SystemExit(0)
            return (*start, 0.0, 0.0)

    return Exits()


def exits_at_once(start, rng):
    raise SystemExit(3)


def moves_away(start, rng):
    """Changes the working folder while the run runs."""

    class Away:
        def state(self, t):
            if t > 1.0:
                os.chdir("/")
            return (*start, 0.0, 0.0)

    return Away()


def strings(start, rng):
    class Strings:
        def state(self, t):
            return ("1.0", "2.0", "0", "0.5")

    return Strings()


def far_away(start, rng):
    class Far:
        def state(self, t):
            return (1e300, 0.0, 0.0, 0.0)

    return Far()
