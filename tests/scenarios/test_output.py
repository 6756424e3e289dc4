"""Tests of the shared run outputs: progress bar, metrics JSON, logs and fall detection."""

import io
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import ConstantVectorSource

from loco_drake.errors import ConfigError
from loco_drake.scenarios.output import (
    ProgressBar,
    default_out_dir,
    fall_detected,
    save_signal_log,
    simulate_with_progress,
    timing_metrics,
    write_metrics,
)


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_non_tty_prints_sparse_lines():
    """Off a terminal the bar prints one line per 25 % step, not one per update."""
    out = io.StringIO()
    with ProgressBar(10.0, "walk", stream=out) as bar:
        for v in np.linspace(0, 10, 201):
            bar.update(v)
    lines = out.getvalue().splitlines()
    assert [line.split(":")[1].split("%")[0].strip() for line in lines] == [
        "0", "25", "50", "75", "100"]
    assert "\r" not in out.getvalue()


def test_progress_bar_tty_redraws_in_place():
    """On a terminal the bar redraws with carriage returns and ends with one newline."""
    out = _Tty()
    with ProgressBar(2.0, "run", stream=out, min_interval=0.0) as bar:
        bar.update(1.0)
        bar.update(2.0)
    text = out.getvalue()
    assert text.count("\r") == 2 and text.endswith("\n") and text.count("\n") == 1
    assert "100.0%" in text and "#" * 30 in text


def test_simulate_with_progress_reaches_end():
    """The simulator ends exactly at end_time and the returned wall time is positive."""
    sim = Simulator(ConstantVectorSource([1.0]))
    out = io.StringIO()
    wall = simulate_with_progress(sim, 0.5, "test", chunk=0.1, stream=out)
    assert sim.get_context().get_time() == 0.5
    assert wall > 0.0 and "100%" in out.getvalue()
    with pytest.raises(ConfigError, match="end_time"):
        simulate_with_progress(sim, 0.2, "test", stream=out)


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
