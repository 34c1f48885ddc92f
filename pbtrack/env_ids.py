"""The Gymnasium ids pbtrack registers (``import pbtrack`` does, where Gymnasium is
installed): the environment's and one for each of the benchmark's splits."""

from __future__ import annotations

ENV_ID = "pbtrack/Track-v0"

SPLIT_IDS = {  # the blocks of scenarios/suites/benchmark.yaml
    "single": "pbtrack/Track-Single-v0",
    "distracted": "pbtrack/Track-Distracted-v0",
    "ambiguous": "pbtrack/Track-Ambiguous-v0",
    "occluded": "pbtrack/Track-Occluded-v0",
}
