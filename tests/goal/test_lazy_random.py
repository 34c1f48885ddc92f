"""Random manoeuvres are drawn lazily: the same path, to the bit, as drawing them all first."""

import numpy as np
import pytest
from conftest import bundled

from pbtrack.assets import bundled_scenarios
from pbtrack.config.schema import RandomMotion
from pbtrack.goal.motion import RandomManoeuvres
from pbtrack.kinematics import unicycle_step
from pbtrack.resolve import load_scenario


def eager_path(rng, x, y, heading, speed, min_turn_radius, mean_segment, horizon):
    """The former implementation, which drew every segment up to the horizon at once."""
    max_rate = speed / min_turn_radius
    starts, xs, ys, headings, rates = [0.0], [x], [y], [heading], []
    t = 0.0
    while True:
        rate = float(rng.uniform(-max_rate, max_rate))
        duration = float(
            np.clip(rng.exponential(mean_segment), 0.5 * mean_segment, 4.0 * mean_segment)
        )
        rates.append(rate)
        t += duration
        if t > horizon:
            break
        x, y, heading = unicycle_step(x, y, heading, speed, rate, duration)
        starts.append(t)
        xs.append(x)
        ys.append(y)
        headings.append(heading)
    starts, xs, ys, headings, rates = map(np.array, (starts, xs, ys, headings, rates))

    def state(t):
        i = int(np.searchsorted(starts, t, side="right")) - 1
        x, y, heading = unicycle_step(
            float(xs[i]),
            float(ys[i]),
            float(headings[i]),
            speed,
            float(rates[i]),
            t - float(starts[i]),
        )
        return x, y, heading, speed

    return state


RANDOM_SCENARIOS = [
    name for name in bundled_scenarios() if isinstance(bundled(name).goal.motion, RandomMotion)
]


@pytest.mark.parametrize("name", RANDOM_SCENARIOS)
@pytest.mark.parametrize("seed", [None, 0, 1, 7])
def test_lazy_draw_matches_the_eager_one_bit_for_bit(name, seed):
    scenario = load_scenario(name, seed=seed)
    goal, motion, world = scenario.goal, scenario.goal.motion, scenario.world
    args = (
        goal.x,
        goal.y,
        motion.heading,
        motion.speed,
        motion.min_turn_radius,
        motion.mean_segment,
        world.duration + 1.0,
    )
    eager = eager_path(np.random.default_rng(scenario.seed), *args)
    lazy = RandomManoeuvres(np.random.default_rng(scenario.seed), *args)
    ticks = np.arange(round(world.duration * world.control_hz) + 1) / world.control_hz
    for t in ticks:
        x, y, heading, speed = eager(float(t))
        assert tuple(lazy.state(float(t))) == (x, y, heading, speed)  # exactly equal
    assert "chase_vision" in RANDOM_SCENARIOS and "chase_random" in RANDOM_SCENARIOS


def test_a_very_long_horizon_draws_only_what_is_reached():
    motion = RandomManoeuvres(np.random.default_rng(3), 0.0, 0.0, 0.0, 0.5, 5.0, 0.01, 1e12)
    motion.state(10.0)
    assert len(motion._starts) < 10.0 / 0.005 + 2  # segments last ≥ half the mean
