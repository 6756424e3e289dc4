"""Run outputs shared by all scenarios: progress bar, metrics JSON, signal logs, fall checks.

Only the standard library and numpy are used here, so every command can import it cheaply.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import asdict, is_dataclass
from pathlib import Path

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array, check_positive


class ProgressBar:
    """A progress bar on stderr.

    On a terminal it redraws one line in place (at most every ``min_interval`` seconds); when
    stderr is not a terminal (a log file, CI) it prints a plain line at every ``log_step``
    fraction of the total, so logs stay short.

    Args:
        total: value that means "done" (e.g. the simulated end time [s]), > 0.
        label: text printed before the bar.
        stream: output stream (default ``sys.stderr``).
        width: bar width [characters].
        min_interval: minimum time [s] between terminal redraws.
        log_step: fraction of ``total`` between lines when not on a terminal.
    """

    def __init__(self, total: float, label: str = "", stream=None, width: int = 30,
                 min_interval: float = 0.1, log_step: float = 0.25) -> None:
        self.total = check_positive("total", total)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.width = int(width)
        self.min_interval = float(min_interval)
        self.log_step = check_positive("log_step", log_step)
        isatty = getattr(self.stream, "isatty", None)
        self.is_tty = bool(isatty()) if callable(isatty) else False
        self._start = time.perf_counter()
        self._last_draw = -math.inf
        self._next_log = 0.0
        self._closed = False

    def update(self, value: float) -> None:
        """Report progress ``value`` (same unit as ``total``)."""
        frac = min(max(value / self.total, 0.0), 1.0)
        now = time.perf_counter()
        if self.is_tty:
            if now - self._last_draw >= self.min_interval or frac >= 1.0:
                self._last_draw = now
                filled = int(round(frac * self.width))
                bar = "#" * filled + "-" * (self.width - filled)
                self.stream.write(f"\r{self.label} [{bar}] {100 * frac:5.1f}% "
                                  f"{value:.2f}/{self.total:.2f}  {now - self._start:.1f}s")
                self.stream.flush()
        elif frac >= self._next_log - 1e-12:
            self.stream.write(f"{self.label}: {100 * frac:.0f}% ({value:.2f}/{self.total:.2f}, "
                              f"{now - self._start:.1f}s wall)\n")
            self.stream.flush()
            self._next_log = (math.floor(frac / self.log_step + 1e-9) + 1) * self.log_step

    def close(self) -> None:
        """Finish the bar (ends the terminal line)."""
        if not self._closed and self.is_tty:
            self.stream.write("\n")
            self.stream.flush()
        self._closed = True

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def simulate_with_progress(simulator, end_time: float, label: str = "simulate",
                           chunk: float | None = None, stream=None) -> float:
    """Advance ``simulator`` to ``end_time`` [s] in chunks, drawing a progress bar.

    Args:
        simulator: a Drake ``Simulator`` (initialised or not).
        end_time: simulated end time [s], > the context's current time.
        label: progress bar label.
        chunk: simulated time per ``AdvanceTo`` call [s]; default 1/100 of the duration.
        stream: progress stream (default stderr).

    Returns:
        The wall-clock time [s] spent advancing.
    """
    t0 = simulator.get_context().get_time()
    end_time = float(end_time)
    if not end_time > t0:
        raise ConfigError(f"end_time={end_time!r} must be > current time {t0!r}")
    duration = end_time - t0
    step = check_positive("chunk", chunk) if chunk is not None else duration / 100.0
    start = time.perf_counter()
    with ProgressBar(duration, label, stream=stream) as bar:
        t = t0
        while t < end_time:
            t = min(t + step, end_time)
            simulator.AdvanceTo(t)
            bar.update(t - t0)
    return time.perf_counter() - start


def timing_metrics(sim_time_s: float, wall_time_s: float) -> dict:
    """The shared timing keys: ``sim_time_s``, ``wall_time_s``, ``realtime_factor``."""
    rtf = sim_time_s / wall_time_s if wall_time_s > 0 else float("nan")
    return {"sim_time_s": float(sim_time_s), "wall_time_s": float(wall_time_s),
            "realtime_factor": rtf}


def to_jsonable(value):
    """Convert numpy scalars/arrays, paths, tuples, dataclasses to JSON types; NaN/inf → None."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, Path):
        return str(value)
    if is_dataclass(value) and not isinstance(value, type):
        return to_jsonable(asdict(value))
    if value is None or isinstance(value, str):
        return value
    raise ConfigError(f"metrics value {value!r} of type {type(value).__name__} is not JSON-able")


def write_metrics(path, metrics: dict) -> Path:
    """Write ``metrics`` as indented JSON to ``path`` (parents created); return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(to_jsonable(metrics), indent=2, allow_nan=False) + "\n")
    return path


def default_out_dir(command: str, scenario: str) -> Path:
    """The default output directory ``out/<command>/<scenario>/`` (relative, not created)."""
    return Path("out") / command / scenario


def save_signal_log(path, **arrays) -> Path:
    """Save named signal arrays to a compressed ``.npz`` file (parents created).

    Example: ``save_signal_log(out / "log.npz", t=t, com=com, dcm=dcm)``.
    """
    if not arrays:
        raise ConfigError("save_signal_log needs at least one array")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **{k: np.asarray(v) for k, v in arrays.items()})
    return path


def fall_detected(times, height_above_ground, min_height: float) -> tuple[bool, float | None]:
    """Detect a fall: the first time the CoM height above ground drops below ``min_height``.

    Args:
        times: sample times [s], shape (T,).
        height_above_ground: CoM (or pelvis) height over the ground below it [m], shape (T,).
        min_height: height [m] under which the robot counts as fallen.

    Returns:
        ``(fell, fall_time_s)``; ``fall_time_s`` is None when it did not fall.
    """
    t = as_finite_array("times", times, (None,))
    h = np.asarray(height_above_ground, dtype=float).reshape(-1)
    if h.shape != t.shape:
        raise ConfigError(f"height_above_ground has shape {h.shape}, expected {t.shape}")
    below = np.flatnonzero(~(h >= min_height))  # NaN counts as fallen
    if below.size == 0:
        return False, None
    return True, float(t[below[0]])


def percentile(values, q: float):
    """``q``-th percentile of ``values``, or None when there are none."""
    values = np.asarray(values, dtype=float)
    return float(np.percentile(values, q)) if values.size else None


def controller_metrics(controller, root_context, solver: str) -> dict:
    """The CONTRACT's QP and controller-tick keys of a ``WholeBodyController`` run.

    Returns:
        ``{"qp": {solves, failures, solve_ms_median, solve_ms_p99, solver},
        "controller_tick_ms_median", "controller_tick_ms_p99", "controller_pipelined"}``
        (the last: the QP ran in a second process, one period behind).
    """
    kernel = controller.kernel
    solves, failures = controller.counts(root_context)
    solve_ms = np.asarray(kernel.solve_times) * 1e3
    tick_ms = np.asarray(kernel.tick_times) * 1e3
    return {
        "qp": {"solves": solves, "failures": failures,
               "solve_ms_median": percentile(solve_ms, 50),
               "solve_ms_p99": percentile(solve_ms, 99), "solver": solver},
        "controller_tick_ms_median": percentile(tick_ms, 50),
        "controller_tick_ms_p99": percentile(tick_ms, 99),
        "controller_pipelined": bool(getattr(controller, "pipelined", False)),
    }


def load_scenario_yaml(schema, path):
    """Load a scenario dataclass ``schema`` from YAML with Drake's ``yaml_load_typed``
    (unknown keys are errors) and validate it."""
    from pydrake.common.yaml import yaml_load_typed

    try:
        scenario = yaml_load_typed(schema=schema, filename=str(path))
    except (RuntimeError, KeyError, TypeError) as exc:
        raise ConfigError(f"{schema.__name__} {str(path)!r}: {exc}") from exc
    scenario.validate()
    return scenario


def replay_meshcat(html: bool, out_dir):
    """A Meshcat to record a replay into, when one is wanted and has somewhere to go."""
    if not html or out_dir is None:
        return None
    from pydrake.geometry import Meshcat

    return Meshcat()


def write_run_outputs(out_dir, metrics: dict, make_plots, log_arrays: dict, visualizer=None,
                      meshcat=None) -> dict:
    """Write a whole-body run's outputs into ``out_dir`` and return ``metrics``.

    ``make_plots(out)`` writes the plots and returns their paths; the signal log goes to
    ``log.npz``, the Meshcat recording (when ``meshcat`` is given) to ``replay.html``, and
    ``metrics`` with ``artifacts`` (file names relative to ``out_dir``) to ``metrics.json``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    artifacts = {"plots": [Path(p).name for p in make_plots(out)],
                 "log": save_signal_log(out / "log.npz", **log_arrays).name, "html": None}
    if meshcat is not None:
        from loco_drake.scenarios.replay import save_replay_html

        artifacts["html"] = save_replay_html(visualizer, meshcat, out / "replay.html").name
    metrics["artifacts"] = artifacts
    write_metrics(out / "metrics.json", metrics)
    return metrics
