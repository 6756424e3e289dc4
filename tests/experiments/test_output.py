"""Tests of the shared run outputs: atomic result directories, metrics JSON, logs, falls."""

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.experiments.metrics import fall_detected, timing_metrics
from loco_drake.experiments.output import (
    ResultDirectory,
    check_output_dir,
    default_out_dir,
    save_signal_log,
    write_metrics,
)


def test_write_metrics_converts_numpy_and_nan(tmp_path):
    """numpy scalars/arrays, tuples, paths and dataclasses are converted; NaN/inf become null."""

    @dataclass
    class Qp:
        solves: int = 3
        solve_ms_median: float = float("nan")

    metrics = {"fell": np.bool_(True), "steps_completed": np.int64(7),
               "dcm_error_rms_m": np.float32(0.25), "fall_time_s": float("nan"),
               "peak": np.inf, "series": np.array([1.0, np.nan]), "pair": (1, 2),
               "artifacts": {"log": Path("a/log.npz")}, "qp": Qp()}
    path = write_metrics(tmp_path / "sub" / "metrics.json", metrics)
    data = json.loads(path.read_text())
    assert data == {"fell": True, "steps_completed": 7, "dcm_error_rms_m": 0.25,
                    "fall_time_s": None, "peak": None, "series": [1.0, None], "pair": [1, 2],
                    "artifacts": {"log": "a/log.npz"},
                    "qp": {"solves": 3, "solve_ms_median": None}}
    with pytest.raises(ConfigError, match="JSON"):
        write_metrics(tmp_path / "bad.json", {"x": object()})


def test_timing_and_out_dir():
    """realtime_factor is sim/wall; the default directory is out/<command>/<scenario>."""
    m = timing_metrics(4.0, 2.0)
    assert m == {"sim_time_s": 4.0, "wall_time_s": 2.0, "realtime_factor": 2.0}
    assert default_out_dir("pointmass", "walk_crater") == Path("out/pointmass/walk_crater")


def test_save_signal_log_roundtrip(tmp_path):
    """Arrays saved to the npz log load back unchanged under their names."""
    rng = np.random.default_rng(5)
    t, com = np.linspace(0, 1, 11), rng.normal(size=(11, 3))
    path = save_signal_log(tmp_path / "log.npz", t=t, com=com)
    with np.load(path) as data:
        np.testing.assert_array_equal(data["t"], t)
        np.testing.assert_array_equal(data["com"], com)


def test_fall_detected_first_crossing():
    """The fall time is the first sample below the threshold (NaN counts as fallen)."""
    t = np.linspace(0, 1, 11)
    h = np.array([0.8, 0.8, 0.7, 0.5, 0.6, 0.2, 0.1, 0.1, 0.1, 0.1, 0.1])
    assert fall_detected(t, h, 0.3) == (True, 0.5)
    assert fall_detected(t, np.full(11, 0.8), 0.3) == (False, None)
    h_nan = np.full(11, 0.8)
    h_nan[4] = np.nan
    assert fall_detected(t, h_nan, 0.3) == (True, 0.4)


def test_result_directory_replaces_out_as_a_whole(tmp_path):
    """A committed result replaces the old directory entirely (no file of the old run
    stays), keeps the usual permissions, and leaves no temporary or backup behind."""
    out = tmp_path / "result"
    out.mkdir()
    (out / "replay.html").write_text("old")
    with ResultDirectory(out) as result:
        assert result.path.parent == tmp_path and result.path.name.startswith(".result.")
        (result.path / "metrics.json").write_text("{}")
        assert (out / "replay.html").exists()  # untouched until the commit
        result.commit()
    assert sorted(p.name for p in out.iterdir()) == ["metrics.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result"]
    assert out.stat().st_mode & 0o777 == 0o777 & ~_umask()


def test_result_directory_without_commit_leaves_out_untouched(tmp_path):
    """An exception before the commit removes the temporary directory; ``out`` keeps its
    previous content."""
    out = tmp_path / "result"
    out.mkdir()
    (out / "metrics.json").write_text("previous")
    with pytest.raises(RuntimeError, match="simulated"), ResultDirectory(out) as result:
        (result.path / "metrics.json").write_text("half")
        raise RuntimeError("simulated failure")
    assert (out / "metrics.json").read_text() == "previous"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result"]


def test_check_output_dir_names_the_problem(tmp_path):
    """``out`` naming a file, or below a file, is a ConfigError naming --out; missing
    parents are created."""
    (tmp_path / "file").write_text("x")
    with pytest.raises(ConfigError, match="is a file"):
        check_output_dir(tmp_path / "file")
    with pytest.raises(ConfigError, match="cannot be written"):
        check_output_dir(tmp_path / "file" / "sub")
    assert check_output_dir(tmp_path / "a" / "b" / "out") == tmp_path / "a" / "b" / "out"
    assert (tmp_path / "a" / "b").is_dir() and not (tmp_path / "a" / "b" / "out").exists()


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
