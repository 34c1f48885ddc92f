"""The plug-in registry (pbtrack/plugins.py): names resolve to factories, in process, from
pbtrack's own, from installed packages' entry points, or as ``module:attribute``."""

import importlib.metadata

import pytest

import pbtrack
from pbtrack import plugins
from pbtrack.guidance.laws import LawInput, PnLaw


class Steady:
    """A law that holds a constant yaw rate."""

    def __init__(self, rate: float = 0.1) -> None:
        self.rate = rate

    def yaw_rate(self, law_input: LawInput) -> float:
        return self.rate


@pytest.fixture
def steady():
    pbtrack.register("law", "steady", Steady)
    yield
    plugins.unregister("law", "steady")


def test_a_registered_name_resolves_and_is_listed(steady):
    assert plugins.resolve("law", "steady") is Steady
    assert "steady" in plugins.names("law") and "pn" in plugins.names("law")
    assert not plugins.is_built_in("law", "steady") and plugins.is_built_in("law", "pn")


def test_a_scenario_names_a_registered_law_and_its_options(steady):
    scenario = pbtrack.load_scenario(
        "paper/ex1_stationary",
        {"guidance.law": "steady", "guidance.law_options": {"rate": 0.2}, "world.duration": 2.0},
    )
    trajectory = pbtrack.run(scenario).trajectory
    assert set(trajectory["yaw_rate_cmd"][1:]) == {0.2}  # a user's law steers from t0


def test_a_law_named_but_not_registered_is_one_line_with_the_names():
    with pytest.raises(pbtrack.ScenarioError, match=r"guidance\.law: unknown guidance law "):
        pbtrack.load_scenario("paper/ex1_stationary", {"guidance.law": "steady"})


def test_pbtracks_own_laws_are_found_by_name_and_built_with_the_heading_gain():
    law = plugins.build("law", "pn", {"heading_gain": 2.0}, "yaw_rate")
    assert isinstance(law, PnLaw) and law.heading_gain == 2.0
    x = LawInput(t=0.0, los=0.1, los_rate=0.05, range=5.0, heading=0.2, speed=1.0,
                 nav_constant=3.0, c=0.0)  # fmt: skip
    assert law.yaw_rate(x) == pytest.approx(3.0 * 0.05 + 2.0 * (3.0 * 0.1 - 0.2))  # (21) + loop


@pytest.mark.parametrize(
    ("kind", "name", "factory", "words"),
    [
        ("sensor", "x", Steady, "unknown kind of plug-in 'sensor'"),
        ("law", "pn", Steady, "'pn' is pbtrack's own guidance law"),
        ("law", "my law", Steady, "is not a plug-in name"),
        ("law", "a:b", Steady, "is not a plug-in name"),
        ("detector", "thing", 3, "is not callable"),
    ],
)
def test_a_wrong_registration_says_why(kind, name, factory, words):
    with pytest.raises(ValueError, match=words):
        pbtrack.register(kind, name, factory)


def test_registrations_travel_to_another_process_by_module_and_name(steady):
    entries = plugins.registrations()
    assert ("law", "steady", f"{__name__}:Steady") in entries
    plugins.unregister("law", "steady")
    plugins.restore(entries)
    assert plugins.resolve("law", "steady") is Steady


def test_a_factory_no_other_process_can_import_is_refused_with_its_name():
    def local(**options):
        return Steady()

    pbtrack.register("law", "local", local)
    try:
        with pytest.raises(ValueError, match=r"'local' .*cannot be imported in a worker"):
            plugins.restore(plugins.registrations())
    finally:
        plugins.unregister("law", "local")


def test_an_installed_packages_entry_point_resolves(monkeypatch):
    point = importlib.metadata.EntryPoint(
        name="steady_ep", value=f"{__name__}:Steady", group="pbtrack.laws"
    )
    real = importlib.metadata.entry_points
    monkeypatch.setattr(
        importlib.metadata,
        "entry_points",
        lambda group=None, **kw: [point] if group == "pbtrack.laws" else real(group=group, **kw),
    )
    assert plugins.resolve("law", "steady_ep") is Steady
    assert "steady_ep" in plugins.names("law")
    broken = importlib.metadata.EntryPoint(name="gone", value="no_such:x", group="pbtrack.laws")
    monkeypatch.setattr(importlib.metadata, "entry_points", lambda group=None, **kw: [broken])
    with pytest.raises(ValueError, match=r"installed guidance law 'gone' .*cannot be imported"):
        plugins.resolve("law", "gone")


def test_a_misspelt_name_gets_the_nearest_one():
    with pytest.raises(pbtrack.ScenarioError, match=r"'circel' \(did you mean 'circle'\?\)"):
        pbtrack.load_scenario("chase_vision", {"goal.motion": {"type": "circel", "speed": 1.0}})


def test_eval_refuses_a_registration_no_worker_could_import_before_making_its_folder(
    tmp_path, capsys
):
    from pbtrack.cli import main

    def local(**options):
        return Steady()

    pbtrack.register("law", "local", local)
    try:
        assert main(["eval", "smoke", "--workers", "2", "--out", str(tmp_path / "out")]) == 2
    finally:
        plugins.unregister("law", "local")
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "'local'" in err and "cannot be imported in a worker" in err
    assert not (tmp_path / "out").exists()
