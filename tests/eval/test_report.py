"""Summaries from records: counts, the Wilson interval by hand, and the results log."""

import json
import math

import pytest

from pbtrack.eval import intervals
from pbtrack.eval.report import summarise, summary_csv
from pbtrack.eval.results import ResultsLog


def _record(seed, captured, time=None, cell=None, status="ok", collisions=0):
    metrics = {
        "captured": captured,
        "capture_time": time,
        "los_rmse_in_view_deg": 0.01 * (seed + 1),
        "detection_rate": 1.0,
        "collisions": collisions,
        "min_clearance": 0.5 + seed,
    }
    record = {
        "id": f"b/x/seed={seed}",
        "block": "b",
        "cell": cell or {"x": "1"},
        "seed": seed,
        "status": status,
    }
    return record | ({"metrics": metrics} if status == "ok" else {"error": "ValueError: no"})


def wilson(k, n, z=1.959963984540054):
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half


def test_the_interval_is_scipys_wilson_interval_bit_for_bit():
    """pbtrack computes it as SciPy does, without importing scipy.stats (0.7 s a report)."""
    from scipy.stats import binomtest

    for n in (1, 2, 5, 20, 40, 60, 137, 400):
        for k in range(n + 1):
            ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
            assert intervals.wilson(k, n) == (float(ci.low), float(ci.high)), (k, n)


def test_a_cell_row_counts_and_its_interval_matches_wilsons_formula():
    records = [
        _record(0, True, 10.0),
        _record(1, True, 20.0),
        _record(2, False),
        _record(3, True, 30.0, collisions=2),
        _record(4, False),
        _record(5, None, status="failed"),
    ]
    (row,) = summarise(records)
    assert (row.episodes, row.failed, row.captured) == (5, 1, 3)
    assert row.capture_rate == pytest.approx(0.6)
    low, high = wilson(3, 5)
    assert (row.ci_low, row.ci_high) == (pytest.approx(low), pytest.approx(high))
    assert low == pytest.approx(0.2307, abs=1e-4) and high == pytest.approx(0.8824, abs=1e-4)
    assert row.capture_time_median == 20.0
    assert row.capture_time_p90 == pytest.approx(28.0)  # linear between 20 and 30
    assert row.los_rmse_in_view_deg == pytest.approx(0.03)
    assert (row.collisions, row.episodes_with_collision, row.min_clearance) == (2, 1, 0.5)
    csv_text = summary_csv([row])
    assert csv_text.splitlines()[0].startswith("block,x,episodes,failed,captured")


def test_the_log_drops_a_line_cut_short_and_repairs_it(tmp_path):
    path = tmp_path / "results.jsonl"
    log = ResultsLog(path)
    for name in "ab":
        log.append(
            {"id": name, "block": "x", "cell": {}, "seed": 0, "status": "failed", "error": "e"}
        )
    log.close()
    with open(path, "a", encoding="utf-8") as f:
        f.write('{"id": "c", "sta')  # a crash mid-write
    assert [r["id"] for r in log.read()] == ["a", "b"]
    assert log.repair() == 1
    assert [json.loads(line)["id"] for line in path.read_text().splitlines()] == ["a", "b"]
    assert log.repair() == 0


def test_false_captures_are_counted_apart_and_shown_beside_the_caught():
    from pbtrack.eval.report import summary_markdown

    records = [_record(0, True, 10.0), _record(1, False), _record(2, False)]
    records[1]["metrics"]["end_reason"] = "false_capture"
    records[2]["metrics"]["end_reason"] = "timeout"
    (row,) = summarise(records)
    assert (row.captured, row.false_captures) == (1, 1)
    assert "| 1 (1 false) |" in summary_markdown([row], records, "t", "", "")


def test_a_suite_of_one_factor_per_block_gets_a_sweep_plot_and_a_level_column(tmp_path):
    from pbtrack.eval.report import summary_markdown, sweeps, write_reports

    records = [
        _record(s, True, 10.0 + s, cell={factor: level}) | {"block": block}
        for block, factor in (("noise", "camera.noise"), ("blur", "camera.exposure"))
        for level in ("0", "1")
        for s in range(2)
    ]
    rows = summarise(records)
    assert list(sweeps(rows)) == ["noise", "blur"]
    assert "| block | level |" in summary_markdown(rows, records, "t", "", "")
    written = write_reports(tmp_path, records)
    assert tmp_path / "factor_sweeps.png" in written


def test_a_sweep_where_nothing_is_caught_keeps_the_oracles_zero_and_says_no_captures():
    """The oracle's LOS RMSE of exactly 0 is drawn (▼ on the log axis' floor) and no line
    runs down to it; the capture-time panel says that nothing was caught."""
    from pbtrack.eval.report import factor_sweeps_figure

    records = [
        _record(s, False, cell={"perception.mode": mode})
        | {"block": "chase", "id": f"chase/{mode}/seed={s}"}
        for mode in ("oracle", "vision")
        for s in range(2)
    ]
    for r in records:
        rmse = 0.0 if r["cell"]["perception.mode"] == "oracle" else 0.05
        r["metrics"].update(los_rmse_in_view_deg=rmse, los_rmse_all_deg=rmse)
    figure = factor_sweeps_figure(summarise(records))
    _, los, times = figure.axes
    floor = los.get_ylim()[0]
    drawn = [line for line in los.get_lines() if len(line.get_xdata())]
    zeros = [line for line in drawn if line.get_marker() == "v"]
    assert [list(line.get_xdata()) for line in zeros] == [[0], [0]]  # oracle, both series
    assert all(line.get_ydata()[0] > 0 for line in zeros)
    for line in drawn:
        ys = [y for y in line.get_ydata() if y == y]  # drawn points only (not NaN)
        assert all(y > floor for y in ys), line.get_label()
    assert {line.get_label() for line in los.get_lines()} >= {"in view", "every tick", "0 (exact)"}
    assert [t.get_text() for t in times.texts] == ["no captures"]


def test_the_summary_row_shows_the_capture_rate_and_the_collision_rate_and_the_check():
    from pbtrack.eval.report import summary_markdown

    records = [_record(k, k < 3, 10.0 + k, collisions=2 if k == 0 else 0) for k in range(4)]
    for r in records:  # scored by today's rule: every capture came within 0.5 m but one
        r["metrics"] |= {"capture_radius": 0.5, "min_range": 0.45}
    records[2]["metrics"]["min_range"] = 0.7
    rows = summarise(records)
    text = summary_markdown(rows, records, "t", "", "")
    row = next(line for line in text.splitlines() if line.startswith("| b |"))
    low, high = wilson(3, 4)
    assert f"| 3 | 75 % ({100 * low:.0f} %–{100 * high:.0f} %) |" in row
    assert "| 25 % (2) |" in row  # one episode of four touched, twice
    assert "1 did not: `b/x/seed=2`" in text
