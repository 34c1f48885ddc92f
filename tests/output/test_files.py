import json

import numpy as np
import pytest

from pbtrack.output.files import atomic_open, write_columns_csv, write_json


def test_a_failed_write_leaves_neither_the_file_nor_a_temporary(tmp_path):
    target = tmp_path / "metrics.json"
    with pytest.raises(RuntimeError), atomic_open(target) as f:
        f.write('{"captured": ')
        raise RuntimeError("crash half way")
    assert list(tmp_path.iterdir()) == []


def test_a_failed_rewrite_keeps_the_old_complete_file(tmp_path):
    target = tmp_path / "metrics.json"
    write_json(target, {"captured": True})
    with pytest.raises(KeyboardInterrupt), atomic_open(target) as f:
        f.write("{")
        raise KeyboardInterrupt
    assert json.loads(target.read_text()) == {"captured": True}
    assert [p.name for p in tmp_path.iterdir()] == ["metrics.json"]


def test_csv_floats_read_back_bit_for_bit(tmp_path):
    values = np.array([0.1, 1 / 3, np.pi * 1e-17, 2.0**60 + 1.0, np.inf])
    write_columns_csv(tmp_path / "t.csv", {"a": values, "mode": np.array(["x"] * 5, dtype=object)})
    lines = (tmp_path / "t.csv").read_text().splitlines()
    assert lines[0] == "a,mode"
    np.testing.assert_array_equal([float(line.split(",")[0]) for line in lines[1:]], values)


def test_json_refuses_nan_rather_than_writing_invalid_json(tmp_path):
    with pytest.raises(ValueError):
        write_json(tmp_path / "m.json", {"x": float("nan")})
    assert list(tmp_path.iterdir()) == []


def test_a_full_disk_names_the_file_and_leaves_nothing(tmp_path, monkeypatch):
    import errno
    import os

    import pytest

    from pbtrack.output import files

    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(files.os, "fsync", full)
    with pytest.raises(OSError) as error:
        files.write_text(tmp_path / "metrics.json", "{}")
    assert error.value.errno == errno.ENOSPC
    assert error.value.filename == str(tmp_path / "metrics.json")
    assert os.listdir(tmp_path) == []
