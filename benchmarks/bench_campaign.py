"""Push campaigns on Dask: throughput with 1 and 2 workers, and Dask's cost per case.

The same small standing campaign (a grid of directions and one force, short runs) is run
by :func:`loco_drake.campaigns.execute.execute_chains`, the campaign's own loop (CSV rows
appended and synced as each case finishes), on one ``LocalCluster`` of single-threaded
worker processes:

- **2 workers**, then **1 worker** (the cluster scaled down): cases per second and their
  ratio (the speedup of the second worker; at most 2 on a machine with 2 free cores);
- **plain loop**: the same cases by ``run_case`` one after the other in this process,
  right after the 1-worker run (the ratio of the two wall times);
- **Dask overhead per case**, from the 1-worker run alone: (its wall time − the sum of the
  case function's own wall times, as the rows record them) / cases: submitting, sending
  the case and its row, scheduling, and the loop's CSV writes. Measured within one run,
  it does not depend on the load of the machine changing between runs as the ratio does.

Cluster start-up is not timed: every worker (and this process) first runs one case, so
imports, compilation and caches are warm. Quick mode uses a few 0.05 s runs.
"""

from __future__ import annotations

import logging
import tempfile
import time
from pathlib import Path

from loco_drake.campaigns.campaign import plan_campaign
from loco_drake.campaigns.cases import run_case
from loco_drake.campaigns.execute import execute_chains
from loco_drake.campaigns.results import ResultsStore
from loco_drake.campaigns.spec import PushCampaignSpec

WORKERS = 2
SCALE_TIMEOUT_S = 60.0


def campaign_spec(quick: bool) -> PushCampaignSpec:
    """The benchmarked campaign: 4 directions (quick) or 12, one 60 N push at 0.02 s,
    runs of 0.05 s (quick) or 0.5 s."""
    return PushCampaignSpec(experiment="stand", directions=4 if quick else 12,
                            magnitudes=[60.0], phases=[0.02], durations=[0.02],
                            duration=0.05 if quick else 0.5, max_retries=0)


def _cases(spec) -> list:
    return [chain.next_case() for chain in plan_campaign(spec).chains]


def _timed_campaign(client, spec, folder: Path) -> tuple[float, float]:
    """[s] wall time of ``execute_chains`` over the campaign (a fresh results file) and
    the sum of the cases' own wall times."""
    store = ResultsStore(folder / f"results_{time.monotonic_ns()}.csv")
    start = time.perf_counter()
    stats = execute_chains(client, plan_campaign(spec).chains, store)
    seconds = time.perf_counter() - start
    if stats.errors:
        raise RuntimeError(f"{stats.errors} benchmark cases failed: {list(store.rows)}")
    return seconds, sum(row["wall_time_s"] for row in store.rows.values())


def _timed_loop(cases: list) -> float:
    run_case(cases[0])  # warm
    start = time.perf_counter()
    for case in cases:
        run_case(case)
    return time.perf_counter() - start


def _scale_to_one(client, cluster) -> None:
    cluster.scale(1)
    deadline = time.monotonic() + SCALE_TIMEOUT_S
    while len(client.nthreads()) != 1:
        if time.monotonic() > deadline:
            raise RuntimeError("the cluster did not scale down to 1 worker")
        time.sleep(0.05)


def measure(quick: bool) -> dict:
    """Wall times [s] of the campaign on 2 and 1 workers (and of the 1-worker cases
    themselves) and of the plain loop."""
    from distributed import Client, LocalCluster

    spec = campaign_spec(quick)
    cases = _cases(spec)
    with tempfile.TemporaryDirectory() as tmp, \
            LocalCluster(n_workers=WORKERS, threads_per_worker=1, processes=True,
                         dashboard_address=":0", silence_logs=logging.ERROR) as cluster, \
            Client(cluster) as client:
        client.run(run_case, cases[0])  # every worker warm
        two, _ = _timed_campaign(client, spec, Path(tmp))
        _scale_to_one(client, cluster)
        one, inside = _timed_campaign(client, spec, Path(tmp))
    return {"cases": len(cases), "two": two, "one": one, "one_cases": inside,
            "loop": _timed_loop(cases), "sim_s": spec.duration}


def run(quick: bool) -> list[dict]:
    """Throughput rows (1 and 2 workers, their ratio) and the Dask overhead per case."""
    m = measure(quick)
    n = m["cases"]
    case = f"stand push campaign, {n} cases of {m['sim_s']:g} s"
    overhead_ms = 1e3 * (m["one"] - m["one_cases"]) / n
    return [
        {"case": case, "metric": "throughput, 1 worker", "unit": "cases/s",
         "value": n / m["one"]},
        {"case": case, "metric": f"throughput, {WORKERS} workers", "unit": "cases/s",
         "value": n / m["two"]},
        {"case": case, "metric": f"throughput, {WORKERS} workers / 1 worker", "unit": "×",
         "value": m["one"] / m["two"],
         "note": "same LocalCluster, scaled down to 1 worker for the second run; at most "
                 f"{WORKERS} with {WORKERS} free cores"},
        {"case": case, "metric": "wall time per case, plain loop in one process",
         "unit": "ms", "value": 1e3 * m["loop"] / n},
        {"case": case, "metric": "wall time per case, Dask (1 worker) / plain loop",
         "unit": "×", "value": m["one"] / m["loop"]},
        {"case": case, "metric": "Dask overhead per case (1 worker: wall − cases' own)",
         "unit": "ms", "value": overhead_ms,
         "note": "submission, transfer of the case and its row, scheduling and the CSV "
                 "append; cluster start-up excluded (every worker warmed by one case)"},
    ]


if __name__ == "__main__":
    for row in run(quick=False):
        print(row)
