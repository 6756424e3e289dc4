"""The rows of a push campaign and ``results.csv``, written one finished case at a time.

Every finished case is one row (:data:`RESULT_COLUMNS`), appended, flushed and synced to
disk as soon as it is known, so an interrupted or crashed campaign keeps every row it
finished. :class:`ResultsStore` reads an existing file back (a half-written last line, cut
off by a crash, is dropped) so a rerun skips the finished cases; a case whose row holds an
error (an exception, a lost worker) is run again and its new row appended (the last row of
a case is the one read).
"""

from __future__ import annotations

import csv
import os
import socket
from pathlib import Path

from loco_drake.errors import ConfigError

#: Name of the results file in a campaign's ``--out``.
RESULTS_FILE = "results.csv"
#: Columns of every campaign's rows that say what became of the case, and their types.
OUTCOME_TYPES = {
    "completed": bool, "survived": bool, "fell": bool, "fall_time_s": float,
    "failure": str, "error": str,
    "dcm_error_rms_m": float, "dcm_error_max_m": float, "foothold_error_max_m": float,
    "qp_failures": int, "steps_completed": int, "steps_planned": int,
    "sim_time_s": float, "wall_time_s": float, "worker": str,
}
#: Columns of a push campaign's ``results.csv`` and their types (str, float, int or bool;
#: empty is None).
COLUMN_TYPES = {
    "case_id": str, "experiment": str, "scenario": str, "robot": str,
    "angle_deg": float, "force_n": float, "phase": float, "push_start_s": float,
    "push_duration_s": float, "seed": int, **OUTCOME_TYPES,
}
RESULT_COLUMNS = tuple(COLUMN_TYPES)
#: Metrics copied into a row as they are.
METRIC_COLUMNS = ("fell", "fall_time_s", "dcm_error_rms_m", "dcm_error_max_m",
                  "foothold_error_max_m", "steps_completed", "steps_planned", "sim_time_s")


def survived(experiment: str, metrics: dict, error: str | None) -> bool:
    """The case was survived: no error, the run completed and did not fall, and
    (``walk``) every planned step was completed, (``stand``) the QP never failed."""
    if error is not None or not metrics.get("completed") or metrics.get("fell"):
        return False
    if experiment == "walk":
        return metrics.get("steps_completed") == metrics.get("steps_planned")
    return (metrics.get("qp") or {}).get("failures") == 0


def outcome(experiment: str, metrics: dict, error: str | None, wall_time_s: float) -> dict:
    """The :data:`OUTCOME_TYPES` columns of a case from its run's ``metrics`` (empty after
    an ``error``); ``wall_time_s`` [s] is the whole case (config, build and simulation)."""
    failure = metrics.get("failure") or {}
    row = {"completed": bool(metrics.get("completed", False)),
           "survived": survived(experiment, metrics, error),
           "failure": failure.get("message"), "error": error,
           "qp_failures": (metrics.get("qp") or {}).get("failures"),
           "wall_time_s": float(wall_time_s),
           "worker": f"{socket.gethostname()}:{os.getpid()}"}
    row.update({key: metrics.get(key) for key in METRIC_COLUMNS})
    return row


def case_row(case, metrics: dict, error: str | None, wall_time_s: float) -> dict:
    """The row of the push ``case`` from its run's ``metrics`` (empty after an ``error``);
    ``wall_time_s`` [s] is the whole case (config, build and simulation)."""
    row = {"case_id": case.case_id, "experiment": case.context.experiment,
           "scenario": case.context.scenario, "robot": case.context.robot,
           "angle_deg": case.angle_deg, "force_n": case.force_n, "phase": case.phase,
           "push_start_s": case.push_start_s, "push_duration_s": case.push_duration_s,
           "seed": case.seed,
           **outcome(case.context.experiment, metrics, error, wall_time_s)}
    return {key: row.get(key) for key in RESULT_COLUMNS}


def error_row(case, error: str) -> dict:
    """The row of a case whose task failed outside the case function (its worker died
    more often than allowed, or it raised after every retry); the case's ``row_of``
    (default :func:`case_row`) makes it."""
    row = getattr(case, "row_of", case_row)(case, {}, error, 0.0)
    row["worker"] = None
    return row


def one_line(exc: BaseException, limit: int = 300) -> str:
    """The message of ``exc`` on one line of at most ``limit`` characters."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= limit else text[:limit - 3] + "..."


class ResultsStore:
    """``results.csv`` of a campaign: the rows read back, and appending new ones.

    Args:
        path: the CSV file (created with its header on the first row).
        column_types: its columns and their types (default: a push campaign's,
            :data:`COLUMN_TYPES`).

    Raises:
        ConfigError: the existing file is not this campaign's results (other columns) or
            a value cannot be read.
    """

    def __init__(self, path, column_types: dict | None = None) -> None:
        self.path = Path(path)
        self.types = dict(COLUMN_TYPES if column_types is None else column_types)
        self.columns = tuple(self.types)
        self.rows: dict[str, dict] = {}
        if self.path.exists():
            _drop_partial_line(self.path)
            self.rows = _read_rows(self.path, self.types)

    def __contains__(self, case_id: str) -> bool:
        return case_id in self.rows

    def finished(self, case_id: str) -> bool:
        """``case_id`` has a row without an error (a row with an error is run again)."""
        return case_id in self.rows and self.rows[case_id]["error"] is None

    def __getitem__(self, case_id: str) -> dict:
        return self.rows[case_id]

    def append(self, row: dict) -> None:
        """Append ``row`` (keys: the store's columns) and sync it to disk."""
        new = not self.path.exists() or self.path.stat().st_size == 0
        with open(self.path, "a", newline="", encoding="utf-8") as stream:
            writer = csv.DictWriter(stream, fieldnames=self.columns)
            if new:
                writer.writeheader()
            writer.writerow({key: _text(row.get(key)) for key in self.columns})
            stream.flush()
            os.fsync(stream.fileno())
        self.rows[row["case_id"]] = dict(row)


def _text(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _drop_partial_line(path: Path) -> None:
    """Cut a last line without its newline (a write cut off by a crash)."""
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        with open(path, "r+b") as stream:
            stream.truncate(data.rfind(b"\n") + 1)


def _read_rows(path: Path, types: dict) -> dict[str, dict]:
    with open(path, newline="", encoding="utf-8") as stream:
        reader = csv.DictReader(stream)
        if reader.fieldnames is None:
            return {}
        if tuple(reader.fieldnames) != tuple(types):
            raise ConfigError(f"{str(path)!r} has the columns {reader.fieldnames}, not those "
                              f"of this campaign's results; use another --out")
        rows = {}
        for line, raw in enumerate(reader, start=2):
            row = {key: _parse(path, line, key, raw[key], types[key]) for key in types}
            rows[row["case_id"]] = row
    return rows


def _parse(path: Path, line: int, key: str, text, kind):
    if text is None or text == "":
        return None
    try:
        if kind is bool:
            return {"true": True, "false": False}[text.lower()]
        return kind(text)
    except (KeyError, ValueError) as exc:
        raise ConfigError(f"{str(path)!r} line {line}: {key}={text!r} is not a "
                          f"{kind.__name__}") from exc
