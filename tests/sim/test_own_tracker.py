"""pbtrack.run with a tracker of one's own: any object with act(observation) -> Command."""

import math

import numpy as np
import pytest

import pbtrack


class Straight:
    """Ten lines of policy: drive at the goal's start, steering by the odometry alone."""

    def __init__(self, goal, radius):
        self.goal, self.radius, self.resets = goal, radius, 0

    def reset(self):
        self.resets += 1

    def act(self, observation):
        pose = observation.odometry
        bearing = math.atan2(self.goal[1] - pose.y, self.goal[0] - pose.x)
        error = math.atan2(math.sin(bearing - pose.yaw), math.cos(bearing - pose.yaw))
        near = math.dist(self.goal, (pose.x, pose.y)) < self.radius  # claim the capture
        return pbtrack.Command(1.0, 3.0 * error, 0.0, claim="captured" if near else None)


def test_a_ten_line_policy_drives_a_run_to_capture():
    scenario = pbtrack.load_scenario("paper/ex1_stationary", {"world.duration": 40.0})
    policy = Straight((scenario.goal.x, scenario.goal.y), scenario.world.capture_radius)
    result = pbtrack.run(scenario, tracker=policy)
    t = result.trajectory
    assert policy.resets == 1
    assert result.metrics["end_reason"] == "captured"
    reach = math.hypot(scenario.goal.x - scenario.robot.x, scenario.goal.y - scenario.robot.y)
    # at 1 m/s after the turn, the straight line's length less the capture radius
    radius = scenario.world.capture_radius
    assert result.metrics["capture_time"] == pytest.approx(reach - radius, abs=1.5)
    assert set(t["mode"]) == {"policy"}
    assert np.isnan(t["los_est"]).all() and np.isfinite(t["los_true"]).all()
    assert t["speed_cmd"][-1] == 1.0


def test_the_same_policy_and_seed_give_the_same_bytes():
    scenario = pbtrack.load_scenario("paper/ex1_stationary", {"world.duration": 3.0})
    runs = [pbtrack.run(scenario, tracker=Straight((20.0, 20.0), 0.1)).trajectory for _ in range(2)]
    for key in runs[0]:
        same = runs[0][key].tobytes() == runs[1][key].tobytes() if key != "mode" else None
        assert same is not False and list(runs[0]["mode"]) == list(runs[1]["mode"]), key


def test_a_tracker_without_act_or_giving_no_command_is_refused():
    scenario = pbtrack.load_scenario("paper/ex1_stationary", {"world.duration": 1.0})
    with pytest.raises(TypeError, match="has no act"):
        pbtrack.run(scenario, tracker=object())

    class Wrong:
        def act(self, observation):
            return (1.0, 0.0)

    with pytest.raises(TypeError, match=r"Wrong.act\(\) gave tuple, not a pbtrack.Command"):
        pbtrack.run(scenario, tracker=Wrong())


def test_episode_reset_takes_a_seed_for_the_draws_of_its_episode():
    scenario = pbtrack.load_scenario("chase_random", {"world.duration": 1.0})
    with pbtrack.Episode(scenario) as episode:
        episode.reset(seed=5)
        assert episode.scenario.seed == 5
        five = [episode.goal_motion.state(t) for t in (10.0, 20.0)]
        episode.reset(seed=6)
        six = [episode.goal_motion.state(t) for t in (10.0, 20.0)]
        episode.reset(seed=5)
        again = [episode.goal_motion.state(t) for t in (10.0, 20.0)]
    assert five == again and five != six
    loaded_scenario = pbtrack.load_scenario("chase_random", {"world.duration": 1.0}, seed=5)
    with pbtrack.Episode(loaded_scenario) as loaded:
        loaded.reset()
        assert [loaded.goal_motion.state(t) for t in (10.0, 20.0)] == five
