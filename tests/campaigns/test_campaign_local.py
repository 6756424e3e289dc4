"""Push campaigns of short standing runs on local Dask clusters of worker processes: the
command line, resuming, a case that raises, SIGINT."""

import csv
import json
import signal
import subprocess
import sys
import time

from campaign_helpers import rule_function

from loco_drake.campaigns.campaign import run_push_campaign
from loco_drake.campaigns.cases import CampaignContext, make_case, run_case
from loco_drake.campaigns.results import RESULT_COLUMNS, ResultsStore
from loco_drake.campaigns.spec import PushCampaignSpec
from loco_drake.cli import main

PNG = b"\x89PNG\r\n\x1a\n"


def _rows(out):
    with open(out / "results.csv", newline="") as stream:
        return list(csv.DictReader(stream))


def test_command_on_a_local_cluster_writes_rows_summary_and_plots(tmp_path, capsys):
    """``campaign push`` on a LocalCluster of 2 workers: one row per case with every
    column, a gentle push survived and a violent one not, summary.json with the counts,
    boundaries and 2 workers, and the polar map and survival-rate PNGs."""
    out = tmp_path / "campaign"
    code = main(["campaign", "push", "--experiment", "stand", "--angles", "0,90",
                 "--magnitudes", "100,2500", "--phases", "0.1", "--duration", "0.5",
                 "--workers", "2", "--out", str(out)])
    stdout = capsys.readouterr().out
    assert code == 0, stdout
    rows = _rows(out)
    assert len(rows) == 4 and len({r["case_id"] for r in rows}) == 4
    assert tuple(rows[0]) == RESULT_COLUMNS
    outcome = {(float(r["angle_deg"]), float(r["force_n"])): r["survived"] for r in rows}
    assert outcome == {(0.0, 100.0): "true", (90.0, 100.0): "true",
                       (0.0, 2500.0): "false", (90.0, 2500.0): "false"}
    summary = json.loads((out / "summary.json").read_text())
    assert summary["counts"] == {"cases": 4, "ran": 4, "resumed": 0, "survived": 2,
                                 "fell": 2, "not_completed": 0, "errors": 0}
    assert summary["workers"] == 2 and summary["mode"] == "grid"
    assert [(b["angle_deg"], b["survived_n"], b["failed_n"]) for b in summary["boundaries"]] \
        == [(0.0, 100.0, 2500.0), (90.0, 100.0, 2500.0)]
    assert summary["artifacts"]["plots"] == ["push_map_phase0.png", "survival_rate.png"]
    for name in summary["artifacts"]["plots"]:
        assert (out / name).read_bytes()[:8] == PNG
    assert "campaign push stand still: 4 cases (4 ran, 0 resumed)" in stdout
    assert not [p for p in out.iterdir() if p.name.startswith(".")]


def _spec(**fields):
    return PushCampaignSpec(experiment="stand", angles=[0.0, 120.0, 240.0],
                            magnitudes=[50.0, 100.0], phases=[0.1], duration=0.4, **fields)


def test_rerun_after_an_interruption_runs_only_the_missing_cases(process_scheduler,
                                                                  tmp_path):
    """A campaign whose results.csv was cut to 2 rows (and half a third) reruns only the 4
    missing cases: the 2 rows kept are untouched, every case has one row, the summary
    counts 4 ran and 2 resumed."""
    out = tmp_path / "campaign"
    run_push_campaign(_spec(), out, scheduler=process_scheduler, progress=False)
    lines = (out / "results.csv").read_text().splitlines(keepends=True)
    kept = lines[:3]
    (out / "results.csv").write_text("".join(kept) + lines[3][:30])
    result = run_push_campaign(_spec(), out, scheduler=process_scheduler, progress=False)
    assert result.summary["counts"]["ran"] == 4 and result.summary["counts"]["resumed"] == 2
    again = (out / "results.csv").read_text().splitlines(keepends=True)
    assert again[:3] == kept and len(again) == 1 + 6
    assert len({r["case_id"] for r in _rows(out)}) == 6


def test_a_raising_case_on_worker_processes_is_recorded(process_scheduler, tmp_path):
    """On worker processes, a case function raising for one direction gives that case a
    row with the error after its retries; the other cases' rows are complete."""
    out = tmp_path / "campaign"
    limits = {0.0: 1000.0, 120.0: 1000.0, 240.0: 1000.0}
    result = run_push_campaign(_spec(max_retries=2), out, scheduler=process_scheduler,
                               progress=False, function=rule_function(limits, raise_at=120.0))
    rows = ResultsStore(out / "results.csv").rows.values()
    errors = [r for r in rows if r["error"]]
    assert len(rows) == 6 and len(errors) == 2
    assert {r["angle_deg"] for r in errors} == {120.0}
    assert all(r["error"] == "RuntimeError: no case at 120.0 deg" for r in errors)
    assert result.summary["counts"]["errors"] == 2
    assert all(r["survived"] for r in rows if not r["error"])


def test_an_invalid_case_is_an_error_row_of_the_case_function():
    """``run_case`` catches what a case raises (here an unknown robot) and returns its
    row: not completed, not survived, the error named."""
    context = CampaignContext("stand", "still", "no_such_robot", 0.2)
    row = run_case(make_case(context, 0.0, 10.0, 0.1, 0.1, 0.1))
    assert row["error"].startswith("ConfigError:") and "no_such_robot" in row["error"]
    assert row["completed"] is False and row["survived"] is False


def test_sigint_keeps_the_rows_written(tmp_path):
    """SIGINT during a campaign: ``interrupted``, exit 130, the cluster shut down, the
    rows finished so far in results.csv (whole lines), no summary."""
    out = tmp_path / "campaign"
    proc = subprocess.Popen(
        [sys.executable, "-m", "loco_drake.cli", "campaign", "push", "--experiment", "stand",
         "--directions", "12", "--magnitudes", "50", "--phases", "0.1", "--duration", "0.4",
         "--workers", "1", "--out", str(out)], stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(_lines(out)) < 2:
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert stderr.strip().splitlines()[-1] == "interrupted" and "Traceback" not in stderr
    rows = ResultsStore(out / "results.csv").rows
    assert 1 <= len(rows) < 12 and not (out / "summary.json").exists()


def _lines(out):
    path = out / "results.csv"
    return path.read_text().splitlines() if path.exists() else []
