"""Running the chains of a campaign on Dask distributed.

:func:`campaign_client` gives the one :class:`distributed.Client` a campaign uses: of a new
``LocalCluster`` (one single-threaded worker process per core by default), or connected to
an existing scheduler (``--scheduler ADDRESS``). From there one code path,
:func:`execute_chains`: every chain submits its first case, each finished case is appended
to ``results.csv`` at once and its chain submits the next (so chains run in parallel), until
every chain is finished. Cases already in ``results.csv`` are not submitted: their recorded
outcome is replayed into their chain.

A case function catches its own errors (:func:`~.cases.run_case`); a task that fails
anyway, because it raised or because its worker died, is resubmitted by Dask
(``retries``; a worker lost mid-case makes the scheduler run it on another worker) and, if
it still fails, recorded as a row with the error. On any exception (SIGINT) the pending
cases are cancelled; the rows written so far stay.
"""

from __future__ import annotations

import contextlib
import logging
import os
from dataclasses import dataclass

from loco_drake.campaigns.cases import run_case
from loco_drake.campaigns.results import error_row, one_line
from loco_drake.errors import ConfigError

#: [s] how long connecting to ``--scheduler`` may take.
CONNECT_TIMEOUT_S = 10.0


@dataclass
class ExecutionStats:
    """What :func:`execute_chains` did: cases ``ran`` now, ``resumed`` from
    ``results.csv``, ``fell`` (ran or resumed, not survived), recorded with an error, and
    the cluster's workers and threads when it started."""

    ran: int = 0
    resumed: int = 0
    fell: int = 0
    errors: int = 0
    workers: int = 0
    threads: int = 0


def default_workers() -> int:
    """Worker processes of a ``LocalCluster``: the cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def check_cluster_options(workers: int | None, scheduler: str | None) -> int | None:
    """The workers of a ``LocalCluster`` (default :func:`default_workers`), None with a
    ``scheduler``.

    Raises:
        ConfigError: both given, or ``workers`` is not an integer >= 1.
    """
    if scheduler is not None:
        if workers is not None:
            raise ConfigError("--workers and --scheduler exclude each other")
        return None
    workers = default_workers() if workers is None else workers
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"--workers={workers!r} must be an integer >= 1")
    return workers


@contextlib.contextmanager
def campaign_client(workers: int | None = None, scheduler: str | None = None):
    """The campaign's client: connected to ``scheduler`` (an address), else of a new
    ``LocalCluster(n_workers=workers, threads_per_worker=1, processes=True)`` (default
    :func:`default_workers`); closed (and the cluster shut down) on leaving.

    Raises:
        ConfigError: both given, ``workers`` < 1, or the scheduler cannot be reached.
    """
    from distributed import Client, LocalCluster

    workers = check_cluster_options(workers, scheduler)
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError) as exc:
            raise ConfigError(f"--scheduler={scheduler!r} cannot be reached: "
                              f"{one_line(exc)}") from exc
        with contextlib.closing(client):
            yield client
        return
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=":0", silence_logs=logging.ERROR) as cluster, \
            Client(cluster) as client:
        yield client


def execute_chains(client, chains, store, *, function=run_case, retries: int = 0,
                   progress=None) -> ExecutionStats:
    """Run ``chains`` on ``client`` until all are finished, appending each finished case's
    row to ``store`` (a :class:`~.results.ResultsStore`) and reporting to ``progress``
    (a :class:`~.progress.CampaignProgress`, optional). Returns the stats."""
    return _Executor(client, store, function, retries, progress).run(chains)


class _Executor:
    """The loop of :func:`execute_chains` and its state."""

    def __init__(self, client, store, function, retries: int, progress) -> None:
        from distributed import as_completed

        self.client, self.store, self.function = client, store, function
        self.retries, self.progress = retries, progress
        self.pending: dict = {}
        self.queue = as_completed()
        threads = client.nthreads()
        self.stats = ExecutionStats(workers=len(threads), threads=sum(threads.values()))

    def run(self, chains) -> ExecutionStats:
        try:
            for chain in chains:
                self._advance(chain, None)
            self._report(chains)
            for future in self.queue:
                chain, case = self.pending.pop(future)
                row = _row_of(future, case)
                future.release()
                self.store.append(row)
                self.stats.ran += 1
                self._count(row)
                self._advance(chain, bool(row["survived"]))
                self._report(chains)
        finally:
            if self.pending:
                self.client.cancel(list(self.pending))
        return self.stats

    def _advance(self, chain, survived: bool | None) -> None:
        """Submit the chain's next case, replaying the outcomes of finished ones."""
        case = chain.next_case(survived)
        while case is not None and self.store.finished(case.case_id):
            row = self.store[case.case_id]
            self.stats.resumed += 1
            self._count(row)
            case = chain.next_case(bool(row["survived"]))
        if case is not None:
            future = self.client.submit(self.function, case, retries=self.retries,
                                        pure=False)
            self.pending[future] = (chain, case)
            self.queue.add(future)

    def _count(self, row: dict) -> None:
        self.stats.fell += not row["survived"]
        self.stats.errors += row["error"] is not None

    def _report(self, chains) -> None:
        if self.progress is None:
            return
        stats = self.stats
        self.progress.update(done=stats.ran + stats.resumed, fell=stats.fell,
                             failed=stats.errors, resumed=stats.resumed,
                             running=min(len(self.pending), max(stats.threads, 1)),
                             total=sum(chain.expected() for chain in chains))


def _row_of(future, case) -> dict:
    """The row a finished ``future`` of ``case`` returned, or its error row."""
    try:
        row = future.result()
    except Exception as exc:  # noqa: BLE001 - recorded in the row
        return error_row(case, f"{type(exc).__name__}: {one_line(exc)}")
    if not isinstance(row, dict) or row.get("case_id") != case.case_id:
        return error_row(case, f"the case function returned {one_line(repr(row))}")
    return row
