"""The end of a push campaign: the boundary of every (direction, phase, duration) and
``summary.json``, written atomically (a temporary file, then ``os.replace``)."""

from __future__ import annotations

import dataclasses
import json
import os
import tempfile
from pathlib import Path

from loco_drake.experiments.output import to_jsonable

#: Name of the summary file in a campaign's ``--out``.
SUMMARY_FILE = "summary.json"


def grid_boundary(trials: list[tuple[float, bool]]) -> dict:
    """The boundary of a grid: ``survived_n`` the largest force [N] survived with every
    smaller one (None: the smallest failed), ``failed_n`` the smallest failed (None: none
    failed), ``non_monotone`` some force above a failed one was survived."""
    ordered = sorted(trials)
    failed = next((force for force, ok in ordered if not ok), None)
    below = [force for force, ok in ordered if failed is None or force < failed]
    return {"survived_n": below[-1] if below else None, "failed_n": failed,
            "non_monotone": any(ok and force > failed for force, ok in ordered)
            if failed is not None else False}


def chain_rows(chains, rows: dict) -> dict[tuple, list[dict]]:
    """Key ``(angle_deg, phase, push_duration_s)`` → the rows of its cases, in order."""
    grouped: dict[tuple, list[dict]] = {}
    for chain in chains:
        grouped.setdefault(chain.key, []).extend(
            rows[case.case_id] for case in chain.cases if case.case_id in rows)
    return grouped


def boundaries(chains, rows: dict, mode: str) -> list[dict]:
    """Per (direction, phase, duration): the boundary survived/failed [N] (a bisection's
    :class:`~loco_drake.experiments.search.SearchResult`, or :func:`grid_boundary`), the
    push start [s] and the count of trials and errors."""
    starts = {chain.key: chain.push_start_s for chain in chains}
    results = {chain.key: chain.result for chain in chains if chain.result is not None}
    out = []
    for key, key_rows in chain_rows(chains, rows).items():
        trials = [(row["force_n"], bool(row["survived"])) for row in key_rows]
        if mode == "bisection" and key in results:
            found = {"survived_n": results[key].survived, "failed_n": results[key].failed,
                     "non_monotone": False}
        else:
            found = grid_boundary(trials)
        angle, phase, duration = key
        out.append({"angle_deg": angle, "phase": phase, "push_start_s": starts[key],
                    "push_duration_s": duration, **found, "trials": len(trials),
                    "errors": sum(row["error"] is not None for row in key_rows)})
    return out


def counts(rows: list[dict], ran: int) -> dict:
    """Cases in all, run now, read back (``resumed``), survived, fell, not completed
    (the simulation failed) and recorded with an error."""
    return {"cases": len(rows), "ran": ran, "resumed": len(rows) - ran,
            "survived": sum(bool(r["survived"]) for r in rows),
            "fell": sum(bool(r["fell"]) for r in rows),
            "not_completed": sum(not r["completed"] for r in rows),
            "errors": sum(r["error"] is not None for r in rows)}


def campaign_summary(spec, context, chains, rows: dict, ran: int, wall_time_s: float,
                     workers: int, threads: int) -> dict:
    """The content of ``summary.json``."""
    own = {case.case_id: rows[case.case_id] for chain in chains for case in chain.cases
           if case.case_id in rows}
    return {"command": "campaign push", "mode": spec.mode,
            "context": dataclasses.asdict(context), "spec": dataclasses.asdict(spec),
            "counts": counts(list(own.values()), ran),
            "boundaries": boundaries(chains, own, spec.mode),
            "wall_time_s": float(wall_time_s), "workers": int(workers),
            "threads": int(threads)}


def write_summary(path, summary: dict) -> Path:
    """Write ``summary`` as indented JSON to ``path`` atomically: into a temporary file
    beside it, synced, then ``os.replace``-d over it."""
    path = Path(path)
    text = json.dumps(to_jsonable(summary), indent=2, allow_nan=False) + "\n"
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp",
                                         dir=path.parent)
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path
