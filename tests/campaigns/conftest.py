"""Fixtures of the campaign tests: Dask clients."""

import logging

import pytest


@pytest.fixture(scope="module")
def threads_client():
    """A client of an in-process cluster of 2 single-threaded workers (no simulation)."""
    from distributed import Client

    with Client(processes=False, n_workers=2, threads_per_worker=1, dashboard_address=":0",
                silence_logs=logging.ERROR) as client:
        yield client


@pytest.fixture(scope="module")
def process_scheduler():
    """The address of a LocalCluster of 2 worker processes, shared by a module's tests."""
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0", silence_logs=logging.ERROR) as cluster:
        yield cluster.scheduler_address
