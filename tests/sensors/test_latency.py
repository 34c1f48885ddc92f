"""A camera with latency, jitter and drops: frames arrive late or never, and the tracker
fuses each at the time it was taken."""

from __future__ import annotations

import numpy as np
import pytest

import pbtrack
from pbtrack.sim.runner import run_scenario
from pbtrack.tracker.vision import VisionPerception

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

DT = 1.0 / 60.0


def _deliveries(world, **camera):
    """(tick, capture tick) of every frame delivered while the robot drives a fixed arc."""
    overrides = {f"camera.{key}": value for key, value in camera.items()}
    scenario = pbtrack.load_scenario("chase_vision", {"world.duration": 10.0, **overrides})
    delivered = []
    with pbtrack.Episode(scenario, world) as episode:
        observation = episode.reset()
        pan = episode.pan
        while not episode.done:
            if observation.frame_due:
                delivered.append((observation.tick, observation.capture()[0]))
            observation = episode.step(pbtrack.Command(0.5, 0.05, pan))
        return delivered, episode.frames_dropped


def test_a_latency_of_k_ticks_delays_every_frame_by_k_ticks(world):
    delivered, dropped = _deliveries(world, latency=3 * DT)
    assert dropped == 0
    ticks = np.array([tick for tick, _ in delivered])
    taken = np.array([round(t / DT) for _, t in delivered])
    assert np.array_equal(ticks - taken, np.full(len(ticks), 3))
    assert np.array_equal(taken, np.arange(len(taken)) * 4)  # every frame, 15 Hz


def test_drops_and_jitter_lose_frames_but_never_reorder_them(world):
    delivered, dropped = _deliveries(world, latency=0.05, jitter=0.2, drop_rate=0.3)
    taken = [t for _, t in delivered]
    assert taken == sorted(taken) and len(set(taken)) == len(taken)
    delays = [tick * DT - t for tick, t in delivered]
    assert min(delays) >= 0.05 - DT / 2 and max(delays) <= 0.25 + DT / 2
    captured = 10.0 * 15 + 1
    assert dropped + len(delivered) <= captured  # the last ones may still be in flight
    assert 0.3 * captured <= dropped <= 0.6 * captured  # drawn drops, and overtaken frames


def _frames_seen(world, latency):
    """Each frame's LOS measurement [rad] by its capture time, the robot on a fixed arc."""
    scenario = pbtrack.load_scenario(
        "chase_vision", {"world.duration": 6.0, "camera.latency": latency}
    )
    vision = VisionPerception(scenario)
    with pbtrack.Episode(scenario, world) as episode:
        observation = episode.reset()
        pan = episode.pan
        vision.pan = pan
        while not episode.done:
            vision.observe(observation)
            observation = episode.step(pbtrack.Command(0.5, 0.05, pan))
    return {round(f.t / DT): (f.los_measured, f.pan) for f in vision.frames}


def test_a_late_frame_shows_the_scene_when_it_was_taken(world):
    """The same frames, taken at the same ticks, measure the same LOS whether they arrive at
    once or 12 ticks (0.2 s) later."""
    now, late = _frames_seen(world, 0.0), _frames_seen(world, 0.2)
    common = sorted(set(now) & set(late))
    assert len(common) >= 80
    for tick in common:
        assert late[tick][0] == pytest.approx(now[tick][0], abs=1e-7), tick
        assert late[tick][1] == now[tick][1], tick  # the pan when it was taken


def test_fusing_at_the_capture_time_pays_for_the_latency(world):
    metrics = {
        compensate: pbtrack.run(
            pbtrack.load_scenario(
                "chase_vision",
                {
                    "world.duration": 15.0,
                    "camera.latency": 0.2,
                    "perception.latency_compensation": compensate,
                },
            ),
            world,
        ).metrics
        for compensate in (True, False)
    }
    assert metrics[True]["los_rmse_all_deg"] < 0.5 * metrics[False]["los_rmse_all_deg"]
    assert metrics[True]["frames_dropped"] == 0


def test_a_run_in_which_no_frame_arrives_ends_cleanly(world):
    scenario = pbtrack.load_scenario("chase_vision", {"world.duration": 1.0, "camera.latency": 2.0})
    metrics = pbtrack.run(scenario, world).metrics
    assert metrics["end_reason"] == "timeout" and metrics["frames"] == 0
    assert metrics["los_rmse_in_view_deg"] is None and metrics["los_rmse_all_deg"] is None


class _Sink:
    def __init__(self):
        self.frames = 0

    def write(self, frame):
        self.frames += 1


def test_rendering_the_past_leaves_the_physics_exactly_as_it_was(world):
    """Under latency a video renders the past scene once more per frame; the world is put
    back bit for bit, so the trajectory is the same with and without it."""
    scenario = pbtrack.load_scenario(
        "chase_vision", {"world.duration": 6.0, "camera.latency": 0.15}
    )
    plain = pbtrack.run(scenario, world).trajectory
    sink = _Sink()
    recorded = run_scenario(scenario, world, sinks=[sink]).trajectory
    assert sink.frames > 50
    for column, values in plain.items():
        kind = np.asarray(values).dtype.kind
        assert np.array_equal(values, recorded[column], equal_nan=kind == "f"), column


def test_camera_delays_are_ignored_under_oracle(world):
    scenario = pbtrack.load_scenario(
        "paper/ex1_stationary", {"world.duration": 3.0, "camera.latency": 0.2}
    )
    metrics = pbtrack.run(scenario, world).metrics
    assert metrics["end_reason"] == "timeout" and "frames_dropped" not in metrics
