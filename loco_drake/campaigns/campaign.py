"""A whole push campaign: check, plan, run on Dask, summarise, plot.

``--out`` holds, as the campaign goes, ``results.csv`` (one row per finished case, see
:mod:`~.results`), and at the end ``summary.json`` (written atomically, see
:mod:`~.summary`) and the plots (:mod:`~.plots`). A rerun into the same ``--out`` skips
the cases already finished there (and in bisection mode replays their outcomes into the
searches); summary and plots then cover every case of the campaign.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from loco_drake.campaigns.cases import base_config, campaign_context, onsets, run_case
from loco_drake.campaigns.chains import make_chains
from loco_drake.campaigns.execute import (
    campaign_client,
    check_cluster_options,
    execute_chains,
)
from loco_drake.campaigns.monte_carlo import (
    SingleCase,
    column_types,
    make_random_cases,
    random_summary,
    run_random_case,
)
from loco_drake.campaigns.monte_carlo_plots import write_random_plots
from loco_drake.campaigns.plots import write_campaign_plots
from loco_drake.campaigns.progress import CampaignProgress
from loco_drake.campaigns.results import RESULTS_FILE, ResultsStore
from loco_drake.campaigns.summary import SUMMARY_FILE, campaign_summary, write_summary
from loco_drake.experiments.output import check_output_dir


@dataclass
class CampaignPlan:
    """The campaign before anything runs: the base config, the context shared by every
    case and the chains of cases."""

    spec: object
    config: object
    context: object
    chains: list = field(default_factory=list)


@dataclass
class CampaignResult:
    """What :func:`run_push_campaign` produced: the ``summary`` (also ``summary.json``),
    the rows of the campaign's cases, the plot files and ``out``."""

    summary: dict
    rows: list[dict]
    plots: list[Path]
    out: Path


def plan_campaign(spec) -> CampaignPlan:
    """Validate ``spec`` and resolve it: base config, context, onsets and chains.

    Raises:
        ConfigError: invalid spec, scenario, robot or onset (before anything runs).
    """
    spec.validate()
    config = base_config(spec)
    context = campaign_context(spec, config)
    return CampaignPlan(spec, config, context, make_chains(spec, context, onsets(spec, config)))


def run_push_campaign(spec, out, *, workers: int | None = None, scheduler: str | None = None,
                      progress: bool = True, function=run_case, stream=None
                      ) -> CampaignResult:
    """Run the push campaign ``spec`` into ``out``.

    Args:
        spec: the :class:`~.spec.PushCampaignSpec`.
        out: the campaign's directory (created; an earlier campaign's rows are kept).
        workers: worker processes of the ``LocalCluster`` (default: one per core).
        scheduler: address of an existing Dask scheduler to use instead.
        progress: show progress on ``stream`` (default stderr).
        function: the case function run on the workers (:func:`~.cases.run_case`).

    Raises:
        ConfigError: invalid spec or ``out``, unreachable scheduler (before anything runs).
    """
    out = check_output_dir(out)
    plan = plan_campaign(spec)
    check_cluster_options(workers, scheduler)
    store = ResultsStore(out / RESULTS_FILE)
    stats, wall = execute_campaign(out, plan.chains, store, f"campaign push "
                                   f"{plan.context.experiment}", spec.max_retries, workers,
                                   scheduler, progress, function, stream)
    summary = campaign_summary(spec, plan.context, plan.chains, store.rows, stats.ran, wall,
                               stats.workers, stats.threads)
    rows = [store[case.case_id] for chain in plan.chains for case in chain.cases]
    plots = write_campaign_plots(out, summary, rows)
    summary["artifacts"] = {"results": RESULTS_FILE, "plots": [p.name for p in plots]}
    write_summary(out / SUMMARY_FILE, summary)
    return CampaignResult(summary, rows, plots, out)


def execute_campaign(out: Path, chains, store, label: str, retries: int, workers, scheduler,
                     progress: bool, function, stream):
    """Run ``chains`` on the campaign's Dask client (:func:`~.execute.campaign_client`)
    into ``store``, with a progress bar labelled ``label``; returns ``(stats, wall
    time [s])``."""
    start = time.perf_counter()
    with campaign_client(workers, scheduler) as client:
        out.mkdir(parents=True, exist_ok=True)
        bar = CampaignProgress(sum(c.expected() for c in chains), label, stream) \
            if progress else None
        try:
            stats = execute_chains(client, chains, store, function=function,
                                   retries=retries, progress=bar)
        finally:
            if bar is not None:
                bar.close()
    return stats, time.perf_counter() - start


def run_random_campaign(spec, out, *, workers: int | None = None,
                        scheduler: str | None = None, progress: bool = True,
                        function=run_random_case, stream=None) -> CampaignResult:
    """Run the Monte-Carlo campaign ``spec`` (a :class:`~.random_spec.RandomCampaignSpec`)
    into ``out``: ``results.csv`` (a row per finished sample, the drawn parameters in
    their own columns), ``summary.json`` (survival rate, error distributions) and the
    plots; arguments as :func:`run_push_campaign`.

    Raises:
        ConfigError: invalid spec, scenario, robot, distributed field or ``out``, or an
            unreachable scheduler (before anything runs).
    """
    out = check_output_dir(out)
    spec.validate()
    config = base_config(spec)
    context = campaign_context(spec, config)
    cases = make_random_cases(spec, context, config)
    check_cluster_options(workers, scheduler)
    columns = cases[0].columns
    store = ResultsStore(out / RESULTS_FILE, column_types(columns))
    chains = [SingleCase(case) for case in cases]
    stats, wall = execute_campaign(out, chains, store, f"campaign random {spec.experiment}",
                                   spec.max_retries, workers, scheduler, progress, function,
                                   stream)
    summary = random_summary(spec, context, cases, store.rows, stats.ran, wall,
                             stats.workers, stats.threads)
    rows = [store[case.case_id] for case in cases if case.case_id in store]
    plots = write_random_plots(out, summary, rows, columns)
    summary["artifacts"] = {"results": RESULTS_FILE, "plots": [p.name for p in plots]}
    write_summary(out / SUMMARY_FILE, summary)
    return CampaignResult(summary, rows, plots, out)
