"""Whole-body QP solve per solver path, on QPs the controller posed in closed loop.

The QPs are recorded (``benchmarks.qp_recording``) from a standing run with a 100 N torso
push (0.45–0.75 s, every tick: the push at 0.5–0.6 s changes the active set) and from the
start of the ``flat`` walk (1.0–2.6 s, every 4th tick: double and single support, a swing
foot touching down).  Each recorded program is loaded into one ``WholeBodyQp`` per solver
(the controller's own ``update``) and solved by

- ``DaqpProgramSolver``: the project's default (Jacobi scaling, DAQP, warm active set);
- ``DrakeProgramSolver(prog, "osqp")``: Drake's ``OsqpSolver`` (eps 1e-7, warm start);
- ``DrakeProgramSolver(prog, "clarabel")``: Drake's ``ClarabelSolver`` (tol 1e-7).

The solvers take turns per QP, each replaying the sequence in order (so warm starts see
what they see in the controller).  Rows: median and p99 of the solve call (reading the
program's data included, ``update`` excluded), the objective gap to the best solver on each
QP (relative to ``max(1, |J_best|)``), the largest bound/row violation, and the failures.
"""

from __future__ import annotations

import gc
import time
from collections import Counter

import numpy as np

from benchmarks.qp_recording import Recording, record
from benchmarks.runner import timing_row
from loco_drake.wbc.qp import WholeBodyQp

SOLVERS = ("daqp", "osqp", "clarabel")
PEER = {"osqp": "Drake OsqpSolver", "clarabel": "Drake ClarabelSolver"}


def recordings(quick: bool) -> list[Recording]:
    """The standing-push and walking recordings (a few ticks each with ``quick``)."""
    if quick:
        return [record("stand", 0.0, 0.02, 1), record("walk", 0.0, 0.02, 1)]
    return [record("stand", 0.45, 0.75, 1), record("walk", 1.0, 2.6, 4)]


def solve_all(rec: Recording, passes: int = 1) -> dict:
    """Solve every QP of ``rec`` with every solver; per solver the times [µs], the
    objectives, the violations and the success flags (``passes`` × QPs entries)."""
    qps = {s: WholeBodyQp(rec.layout, rec.num_limit_rows, s) for s in SOLVERS}
    out = {s: {"t": [], "J": [], "viol": [], "ok": [], "status": []} for s in SOLVERS}
    clock = time.perf_counter
    gc.collect()
    for _ in range(passes):
        for data in rec.qps:
            for name, qp in qps.items():
                qp.update(data.H, data.f, data.lb, data.ub, data.A, data.lower, data.upper)
                t0 = clock()
                result = qp.solve()
                dt = clock() - t0
                o = out[name]
                o["t"].append(dt * 1e6)
                o["ok"].append(bool(result.success))
                o["status"].append(str(result.status))
                x = np.asarray(result.x, dtype=float)
                finite = x.size == data.f.size and bool(np.all(np.isfinite(x)))
                o["J"].append(data.objective(x) if finite else np.inf)
                o["viol"].append(data.violation(x) if finite else np.inf)
    return {s: {k: np.asarray(v) for k, v in o.items()} for s, o in out.items()}


def rows_for(rec: Recording, res: dict) -> list[dict]:
    """Timing and accuracy rows of one recording."""
    n = len(rec.qps)
    contacts = sorted({i.contact for i in rec.inputs})
    case = f"{rec.name}: {n} QPs, {rec.qps[0].f.size} variables, {rec.num_limit_rows} rows"
    J = np.vstack([np.where(res[s]["ok"], res[s]["J"], np.inf) for s in SOLVERS])
    best = J.min(axis=0)
    scale = np.maximum(1.0, np.abs(np.where(np.isfinite(best), best, 1.0)))
    rows = []
    daqp_t = res["daqp"]["t"]
    for s in SOLVERS:
        r = res[s]
        if s == "daqp":
            row = timing_row(case, "QP solve: DaqpProgramSolver (project default)", daqp_t)
        else:
            row = timing_row(case, f"QP solve: DaqpProgramSolver vs DrakeProgramSolver({s!r})",
                             daqp_t, PEER[s], r["t"])
        rows.append(row)
    for s in SOLVERS:
        r = res[s]
        ok = r["ok"] & np.isfinite(best)
        gap = (r["J"][ok] - best[ok]) / scale[ok]
        label = "DAQP" if s == "daqp" else PEER[s]
        rows.append({"case": case, "metric": f"{label}: objective gap to best, max (relative)",
                     "unit": "-", "value": float(gap.max()) if gap.size else 0.0})
        rows.append({"case": case, "metric": f"{label}: objective gap to best, median "
                     "(relative)", "unit": "-", "value": float(np.median(gap)) if gap.size else 0.0})
        viol = r["viol"][r["ok"]]
        rows.append({"case": case, "metric": f"{label}: max constraint violation",
                     "unit": "N m, N, scaled rows",
                     "value": float(viol.max()) if viol.size else 0.0})
        failed = np.flatnonzero(~r["ok"])
        row = {"case": case, "metric": f"{label}: failed solves (non-optimal exit)",
               "unit": "count", "value": float(failed.size)}
        if failed.size:
            by_contact = Counter(str(rec.inputs[k % n].contact) for k in failed)
            row["note"] = (f"of {r['ok'].size} solves; by contact state (left, right): "
                           f"{dict(by_contact)}; statuses {sorted(set(map(str, r['status'][failed])))}")
        rows.append(row)
    rows[0]["note"] = (f"contact states {contacts}; each solver replays the sequence in order "
                       "with its warm start, the three taking turns per QP")
    return rows


def run(quick: bool) -> list[dict]:
    """Rows of the QP solver comparison (see the module docstring)."""
    rows = []
    for rec in recordings(quick):
        rows += rows_for(rec, solve_all(rec, passes=1 if quick else 3))
    return rows


if __name__ == "__main__":
    for row in run(quick=False):
        print(row)
