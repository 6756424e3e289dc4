"""Chains and the executor without simulation: parallel bisection chains, resumed outcomes, a
raising case; the boundary of a grid; progress lines."""

import io
import itertools

from campaign_helpers import rule_function

from loco_drake.campaigns import progress as progress_module
from loco_drake.campaigns.campaign import plan_campaign
from loco_drake.campaigns.execute import execute_chains
from loco_drake.campaigns.progress import CampaignProgress
from loco_drake.campaigns.results import ResultsStore
from loco_drake.campaigns.spec import BisectionSpec, PushCampaignSpec
from loco_drake.campaigns.summary import boundaries, grid_boundary

LIMITS = {0.0: 333.0, 90.0: 120.0, 180.0: 0.0, 270.0: 5000.0}


def test_grid_boundary_is_the_largest_force_survived_below_every_failure():
    """A grid's boundary: the largest force survived with all smaller ones, the smallest
    failed; a survival above a failure is flagged non-monotone."""
    assert grid_boundary([(300.0, False), (100.0, True), (200.0, True)]) == {
        "survived_n": 200.0, "failed_n": 300.0, "non_monotone": False}
    assert grid_boundary([(100.0, False), (200.0, True)]) == {
        "survived_n": None, "failed_n": 100.0, "non_monotone": True}
    assert grid_boundary([(100.0, True)]) == {"survived_n": 100.0, "failed_n": None,
                                              "non_monotone": False}


def _bisection_spec(**fields):
    return PushCampaignSpec(experiment="stand", angles=list(LIMITS), duration=0.5,
                            bisection=BisectionSpec(low=0.0, high=200.0, tolerance=10.0,
                                                    max_value=3200.0),
                            phases=[0.1], **fields)


def _run(client, spec, store, function):
    plan = plan_campaign(spec)
    stats = execute_chains(client, plan.chains, store, function=function, retries=1)
    return plan, stats


def test_bisection_on_a_fake_rule_finds_every_boundary(threads_client, tmp_path):
    """Bisection chains on Dask (a survival rule, no simulation) find each direction's
    boundary within the tolerance (or at max_value), every trial has one row, and the
    chains advance in parallel: the rows of different directions interleave."""
    store = ResultsStore(tmp_path / "results.csv")
    plan, stats = _run(threads_client, _bisection_spec(), store, rule_function(LIMITS))
    found = {b["angle_deg"]: b for b in boundaries(plan.chains, store.rows, "bisection")}
    for angle, limit in LIMITS.items():
        survived, failed = found[angle]["survived_n"], found[angle]["failed_n"]
        if failed is None:
            assert survived == 3200.0 and limit >= 3200.0
        else:
            assert survived <= limit < failed and failed - survived <= 10.0
    trials = sum(len(chain.cases) for chain in plan.chains)
    assert stats.ran == trials == len(store.rows) == len(ResultsStore(store.path).rows)
    order = [row["angle_deg"] for row in ResultsStore(store.path).rows.values()]
    assert sum(a != b for a, b in itertools.pairwise(order)) > len(LIMITS) - 1


def test_bisection_resumes_from_the_rows_it_has(threads_client, tmp_path):
    """A bisection rerun on a truncated results.csv replays the rows kept into the chains
    and runs only the trials that are missing: same boundaries, same rows."""
    path = tmp_path / "results.csv"
    first_plan, first = _run(threads_client, _bisection_spec(), ResultsStore(path),
                             rule_function(LIMITS))
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(lines[:1 + 5]) + lines[6][:20])  # 5 rows and a cut-off one
    plan, again = _run(threads_client, _bisection_spec(), ResultsStore(path),
                       rule_function(LIMITS))
    assert again.resumed == 5 and again.ran == first.ran - 5
    assert boundaries(plan.chains, ResultsStore(path).rows, "bisection") == \
        boundaries(first_plan.chains, ResultsStore(path).rows, "bisection")
    assert len(path.read_text().splitlines()) == 1 + first.ran


def test_a_raising_case_is_a_row_and_the_campaign_goes_on(threads_client, tmp_path):
    """A case function that raises (after its retry) is recorded as a row with the error
    and counts as not survived, so the search of that direction goes on down to the
    tolerance; every other direction runs as without the error."""
    store = ResultsStore(tmp_path / "results.csv")
    plan, stats = _run(threads_client, _bisection_spec(), store,
                       rule_function(LIMITS, raise_at=90.0))
    errors = [row for row in store.rows.values() if row["error"]]
    assert {row["angle_deg"] for row in errors} == {90.0} and stats.errors == len(errors)
    assert all(row["error"] == "RuntimeError: no case at 90.0 deg" and not row["survived"]
               for row in errors)
    assert [row["force_n"] for row in errors] == [200.0, 100.0, 50.0, 25.0, 12.5, 6.25]
    assert all(chain.finished for chain in plan.chains)
    clean = ResultsStore(tmp_path / "clean.csv")
    _run(threads_client, _bisection_spec(), clean, rule_function(LIMITS))
    assert {k: r["survived"] for k, r in store.rows.items() if r["angle_deg"] != 90.0} == \
        {k: r["survived"] for k, r in clean.rows.items() if r["angle_deg"] != 90.0}


def test_grid_runs_every_case_once(threads_client, tmp_path):
    """A grid campaign runs each (direction, magnitude, phase, duration) once; a rerun
    runs nothing."""
    spec = PushCampaignSpec(experiment="stand", angles=[0.0, 90.0], duration=0.5,
                            magnitudes=[100.0, 200.0, 400.0], phases=[0.1, 0.2],
                            durations=[0.1, 0.05])
    store = ResultsStore(tmp_path / "results.csv")
    _, stats = _run(threads_client, spec, store, rule_function(LIMITS))
    assert stats.ran == len(store.rows) == 2 * 3 * 2 * 2
    _, rerun = _run(threads_client, spec, ResultsStore(store.path), rule_function(LIMITS))
    assert rerun.ran == 0 and rerun.resumed == 24


class _Clock:
    def __init__(self):
        self.now = 10.0

    def __call__(self):
        return self.now


def test_progress_lines_show_done_fell_failed_running_and_an_eta(monkeypatch):
    """Off a terminal, a line at the first update, then once per log interval and at
    the close, with the counts and an ETA from the rate of the cases run (resumed ones do
    not count)."""
    clock = _Clock()
    monkeypatch.setattr(progress_module.time, "perf_counter", clock)
    stream = io.StringIO()
    bar = CampaignProgress(20, "campaign push stand", stream=stream, log_interval=5.0)
    bar.update(done=4, fell=0, failed=0, running=2, resumed=4)
    for k in range(1, 11):
        clock.now += 1.0
        bar.update(done=4 + k, fell=k // 3, failed=k // 5, running=2, resumed=4)
    clock.now += 1.0
    bar.update(done=15, fell=3, failed=2, running=1, resumed=4)
    bar.close()
    lines = stream.getvalue().splitlines()
    assert lines[0].startswith("campaign push stand: 4/20 cases done, 0 fell, 0 failed, "
                               "2 running") and lines[0].endswith("ETA ?)")
    assert "9/20 cases done, 1 fell, 1 failed, 2 running (5.0s wall, ETA 11s)" in lines[1]
    assert lines[2].startswith("campaign push stand: 14/20 cases done, 3 fell, 2 failed")
    assert lines[3].startswith("campaign push stand: 15/20 cases done, 3 fell, 2 failed, "
                               "1 running (11.0s wall")
    assert len(lines) == 4  # at 0, 5 and 10 s, and the close


def test_progress_on_a_terminal_is_a_tqdm_bar():
    """On a terminal: a tqdm bar of cases with the counts as postfix."""

    class Tty(io.StringIO):
        def isatty(self):
            return True

    stream = Tty()
    with CampaignProgress(4, "campaign", stream=stream) as bar:
        bar.update(done=2, fell=1, failed=0, running=2)
    text = stream.getvalue()
    assert "\r" in text and "2/4" in text and "fell=1 failed=0 running=2" in text
