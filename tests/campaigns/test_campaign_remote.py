"""Push campaigns on a Dask scheduler and worker started as their own processes, and on a
cluster that loses a worker process in the middle of a case."""

import logging
import os
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest

from loco_drake.campaigns import execute
from loco_drake.campaigns.campaign import run_push_campaign
from loco_drake.campaigns.results import ResultsStore
from loco_drake.campaigns.spec import PushCampaignSpec
from loco_drake.errors import ConfigError

START_TIMEOUT_S = 90.0


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _stop(process: subprocess.Popen) -> None:
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=10)


@pytest.fixture
def dask_processes(tmp_path):
    """``tcp://127.0.0.1:PORT`` of a ``dask scheduler`` with one single-threaded
    ``dask worker``, both subprocesses (``python -m distributed.cli.dask_*``), stopped
    after the test."""
    from distributed import Client

    address = f"tcp://127.0.0.1:{_free_port()}"
    port = address.rsplit(":", 1)[1]
    with open(tmp_path / "dask.log", "w") as log:
        scheduler = subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
             "--port", port, "--no-dashboard", "--dashboard-address", "127.0.0.1:0"],
            stdout=log, stderr=subprocess.STDOUT)
        worker = subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
             "--nworkers", "1", "--host", "127.0.0.1", "--no-dashboard"],
            stdout=log, stderr=subprocess.STDOUT)
        try:
            with Client(address, timeout=START_TIMEOUT_S) as client:
                client.wait_for_workers(1, timeout=START_TIMEOUT_S)
            yield address
        finally:
            _stop(worker)
            _stop(scheduler)


def _spec(angles, **fields):
    return PushCampaignSpec(experiment="stand", angles=angles, magnitudes=[60.0],
                            phases=[0.1], duration=0.4, **fields)


def test_campaign_on_an_existing_scheduler(dask_processes, tmp_path):
    """``scheduler=ADDRESS`` runs the campaign on the scheduler's one worker (the client
    leaves the processes running): one row per case, the summary names 1 worker."""
    out = tmp_path / "campaign"
    result = run_push_campaign(_spec([0.0, 180.0, 270.0]), out, scheduler=dask_processes,
                               progress=False)
    rows = ResultsStore(out / "results.csv").rows
    assert len(rows) == 3 and all(r["survived"] and r["error"] is None for r in rows.values())
    assert len({r["worker"] for r in rows.values()}) == 1
    assert result.summary["workers"] == 1 and result.summary["counts"]["cases"] == 3
    assert (out / "summary.json").exists() and (out / "push_map_phase0.png").exists()


def test_a_worker_killed_in_the_middle_of_a_case_loses_no_row(tmp_path):
    """SIGKILL of a worker process while it simulates a case: Dask runs the case again on
    a live worker, and every case of the campaign still has one row without an error."""
    from distributed import Client, LocalCluster

    out = tmp_path / "campaign"
    angles = [30.0 * i for i in range(8)]
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0", silence_logs=logging.CRITICAL) as cluster, \
            Client(cluster) as client:
        done = {}
        campaign = threading.Thread(target=lambda: done.update(result=run_push_campaign(
            _spec(angles), out, scheduler=cluster.scheduler_address, progress=False)))
        campaign.start()
        killed = _kill_a_busy_worker(client, out)
        campaign.join(timeout=300)
    assert killed is not None and "result" in done
    rows = ResultsStore(out / "results.csv").rows
    assert sorted(r["angle_deg"] for r in rows.values()) == angles
    assert all(r["error"] is None and r["completed"] for r in rows.values())


def _kill_a_busy_worker(client, out):
    """Once a first row is written (the workers are warm), SIGKILL a worker that is
    running a case (its PID asked of the worker itself: this scheduler's
    ``scheduler_info()`` does not list PIDs); the PID."""
    deadline = time.monotonic() + START_TIMEOUT_S
    while time.monotonic() < deadline:
        path = out / "results.csv"
        if path.exists() and len(path.read_text().splitlines()) >= 2:
            busy = [w for w, keys in client.processing().items() if keys]
            if busy:
                time.sleep(0.2)  # into the case's simulation
                pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
                os.kill(pid, signal.SIGKILL)
                return pid
        time.sleep(0.05)
    return None


def test_an_unreachable_scheduler_is_named_before_anything_runs(monkeypatch, tmp_path):
    """``scheduler=`` an address nobody listens on: ConfigError naming it once the
    connection times out; ``--out`` is not created."""
    monkeypatch.setattr(execute, "CONNECT_TIMEOUT_S", 1.0)
    address = f"tcp://127.0.0.1:{_free_port()}"
    with pytest.raises(ConfigError, match=f"--scheduler='{address}' cannot be reached"):
        run_push_campaign(_spec([0.0]), tmp_path / "out", scheduler=address, progress=False)
    assert not (tmp_path / "out").exists()
