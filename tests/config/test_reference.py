"""The JSON Schema that editors use, and the scenario reference generated from it."""

from pathlib import Path

import jsonschema
import pytest

from pbtrack.assets import bundled_scenarios
from pbtrack.config.load import read_scenario_mapping
from pbtrack.config.reference import json_schema, reference_markdown

REFERENCE = Path(__file__).resolve().parents[2] / "docs" / "scenario-reference.md"


def test_the_committed_reference_is_current():
    assert REFERENCE.read_text(encoding="utf-8") == reference_markdown(), (
        "docs/scenario-reference.md is stale: run "
        "`python -m pbtrack.config.reference > docs/scenario-reference.md`"
    )


def test_the_reference_has_a_table_per_section_and_every_key():
    text = reference_markdown()
    for section in ("`world`", "`robot`", "`goal.motion (type: line)`", "`experiment`"):
        assert f"## {section}" in text
    assert "| `duration` | number | `120` | > 0.0, ≤ 86400.0 |" in text


def test_every_key_is_described_by_the_string_under_it():
    defs = json_schema()["$defs"]
    undescribed = [
        f"{name}.{key}"
        for name, model in defs.items()
        for key, prop in model.get("properties", {}).items()
        if not prop.get("description")
    ]
    assert undescribed == []
    width = defs["CameraConfig"]["properties"]["width"]
    assert width["description"] == "Image width [px]."


@pytest.mark.parametrize("name", bundled_scenarios())
def test_every_bundled_scenario_passes_the_json_schema(name):
    jsonschema.validate(read_scenario_mapping(bundled_scenarios()[name]), json_schema())


@pytest.mark.parametrize(
    "bad",
    [
        {"world": {"durration": 10.0}},
        {"world": {"duration": -1.0}},
        {"robot": {"speed": 1e300}},
        {"guidance": {"c": "pie/3"}},
        {"goal": {"motion": {"type": "tele port"}}},  # a name could be a registered plug-in's
        {"goal": {"color": [1.0, 0.0]}},
    ],
)
def test_the_json_schema_rejects_what_validation_rejects(bad):
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, json_schema())


def test_angles_may_be_written_as_text_in_the_schema():
    jsonschema.validate({"guidance": {"c": "-3*pi/4"}, "camera": {"hfov": "60deg"}}, json_schema())
