"""The benchmark command: results files, row protocol, discovery (no timed assertions)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:  # the benchmarks live next to the package, not in it
    sys.path.insert(0, str(REPO))

from benchmarks import runner

MACHINE_KEYS = {"cpu_model", "cores", "python", "numpy", "drake", "date"}


@pytest.fixture(scope="module")
def quick_results(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    proc = subprocess.run(
        [sys.executable, "-m", "benchmarks", "--quick", "--out", str(out)],
        check=False,
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads((out / "results.json").read_text()), (out / "results.md").read_text()


def test_quick_run_writes_machine_and_every_benchmark(quick_results):
    """`--quick --out` writes results.json with the machine description and one error-free
    entry per registered benchmark, and results.md with one section each."""
    report, md = quick_results
    assert MACHINE_KEYS <= set(report["machine"])
    assert report["quick"] is True
    assert {"zmp_compare", "dcm_scaling"} <= set(report["benchmarks"])
    for name, res in report["benchmarks"].items():
        assert res["error"] is None, (name, res["error"])
        assert res["rows"], name
        assert f"## {name}" in md
    assert report["machine"]["cpu_model"] in md


def test_rows_follow_the_protocol_with_finite_positive_timings(quick_results):
    """Every row has the required keys; every timing (µs) row has finite positive medians,
    p99 ≥ median, and a ratio equal to peer median / our median."""
    report, _ = quick_results
    timing_rows = 0
    for res in report["benchmarks"].values():
        for row in res["rows"]:
            assert set(runner.REQUIRED_KEYS) <= set(row)
            assert math.isfinite(row["value"])
            if row["unit"] != "µs":
                continue
            timing_rows += 1
            assert 0.0 < row["value"] <= row["p99"]
            if "peer_value" in row:
                assert 0.0 < row["peer_value"] <= row["peer_p99"]
                assert row["ratio"] == pytest.approx(row["peer_value"] / row["value"], rel=1e-12)
    assert timing_rows >= 12 + 4


def test_zmp_compare_cases_and_com_agreement(quick_results):
    """The comparison covers flat and stairs plans with a ratio target on each, and with
    near-exact ZMP tracking (R = 1e-6) ZmpPlanner's CoM matches the DCM plan's to < 1 mm
    (same ZMP function and consistent initial state: a wrong input would show here)."""
    rows = quick_results[0]["benchmarks"]["zmp_compare"]["rows"]
    cases = {r["case"] for r in rows}
    assert {"flat, heel→toe", "flat, constant eCMP", "stairs +0.12 m, heel→toe"} == cases
    assert sum("target_met" in r for r in rows) == 3
    exact = [r for r in rows if r["unit"] == "m" and "R = 1e-6" in r["metric"]]
    assert len(exact) == 10
    assert all(0.0 <= r["value"] < 1e-3 for r in exact)
    default = [r for r in rows if r["unit"] == "m" and "Drake default" in r["metric"]]
    assert max(r["value"] for r in default) > 1e-3  # R = 0.1 trades ZMP tracking for effort


def test_scaling_has_the_4_step_target(quick_results):
    """The scaling benchmark times both planners per preview length, with the 4-step target."""
    rows = quick_results[0]["benchmarks"]["dcm_scaling"]["rows"]
    assert any(r["case"].startswith("4 steps") and "target_met" in r for r in rows)
    assert all(r["peer"] == "Drake ZmpPlanner" for r in rows)


def test_check_rows_rejects_bad_rows():
    """Rows missing a required key or with a non-finite value are rejected, naming them."""
    good = {"case": "c", "metric": "m", "unit": "µs", "value": 1.0}
    assert runner.check_rows("x", [good]) == [good]
    with pytest.raises(ValueError, match="misses keys"):
        runner.check_rows("x", [{"case": "c", "metric": "m", "value": 1.0}])
    with pytest.raises(ValueError, match="must be finite"):
        runner.check_rows("x", [dict(good, ratio=float("nan"))])
    with pytest.raises(ValueError, match="not a list"):
        runner.check_rows("x", None)


def test_discover_includes_modules_that_define_run(tmp_path, monkeypatch):
    """A `bench_<name>.py` module with `run` is discovered as `<name>`; one without is not;
    registry entries are kept."""
    pkg = tmp_path / "fakebench"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "bench_fast.py").write_text("def run(quick):\n    return []\n")
    (pkg / "bench_plain.py").write_text("def main():\n    pass\n")
    (pkg / "helpers.py").write_text("def run(quick):\n    return []\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    found = runner.discover(pkg, "fakebench", {"other": "fakebench.helpers:run"})
    assert found == {"other": "fakebench.helpers:run", "fast": "fakebench.bench_fast:run"}


def test_unknown_benchmark_name_exits_2(tmp_path, capsys):
    """`--only` with an unknown name exits with status 2 and writes nothing."""
    assert runner.main(["--only", "no_such_bench", "--out", str(tmp_path)]) == 2
    assert "no_such_bench" in capsys.readouterr().err
    assert not (tmp_path / "results.json").exists()


def test_new_benchmarks_are_registered_and_ran(quick_results):
    """The QP-solver, PlaCo, simulation, scaling, BID and WBC benchmarks all joined the
    quick run without error."""
    report, _ = quick_results
    names = {"qp_solvers", "placo", "simulation", "scaling", "bid_plan", "wbc"}
    assert names <= set(report["benchmarks"])
    for name in names:
        assert report["benchmarks"][name]["error"] is None, name


def test_qp_solvers_agree_on_the_recorded_qps(quick_results):
    """Every solver path solves every recorded QP: no failures, objective within 1e-5
    (relative) of the best and constraint violations below 1e-5, with all three solvers
    timed against DAQP (a solver reading stale program data would miss these)."""
    rows = quick_results[0]["benchmarks"]["qp_solvers"]["rows"]
    assert {r["case"].split(":")[0] for r in rows} == {"stand", "walk"}
    assert sum(r.get("peer") in {"Drake OsqpSolver", "Drake ClarabelSolver"} for r in rows) == 4
    for r in rows:
        if "failed solves" in r["metric"]:
            assert r["value"] == 0.0, r
        if "objective gap" in r["metric"]:
            assert 0.0 <= r["value"] < 1e-5, r
        if "violation" in r["metric"]:
            assert 0.0 <= r["value"] < 1e-5, r


def test_placo_row_maps_the_state_or_is_skipped_with_a_note(quick_results):
    """With placo importable, the Drake and pinocchio models of the same URDF give the same
    CoM for the mapped states (< 1e-9 m), PlaCo solves every tick and its total normal
    force is within 50 N of F_des,z; without placo the single row says it was skipped."""
    rows = quick_results[0]["benchmarks"]["placo"]["rows"]
    if len(rows) == 1:
        assert "skipped" in rows[0]["note"]
        return
    by = {r["metric"]: r for r in rows}
    com = next(r for m, r in by.items() if m.startswith("CoM difference"))
    assert com["value"] < 1e-9
    ok = by["PlaCo solves reported successful"]
    assert ok["value"] == float(ok["note"].split()[-1])
    assert next(r for m, r in by.items() if "normal force" in m)["value"] < 50.0
    assert any(r.get("peer") == "PlaCo DynamicsSolver" and "ratio" in r for r in rows)


def test_simulation_split_adds_up(quick_results):
    """For each scenario the plant, controller and planner parts are positive (exclusive
    timing: nested calls are not counted twice) and sum to the wall time per tick, the QP
    kernel is part of the controller (synchronous runs; pipelined, it runs in the worker),
    and the timed run's RTF is 1 ms / that time; the headline RTF comes from a run without
    the timers.  Each also has a pipelined run and the ratio of the two RTFs."""
    rows = quick_results[0]["benchmarks"]["simulation"]["rows"]
    cases = {r["case"].split(",")[0] for r in rows}
    assert {"stand", "walk", "run", "plant alone"} == cases
    runs = [(kind, pipelined) for kind in ("stand", "walk", "run") for pipelined in (False, True)]
    for kind, pipelined in runs:
        def wanted(case, kind=kind, pipelined=pipelined):
            head = case.split(",")
            return head[0] == kind and (head[1].strip() == "pipelined QP") == pipelined
        part = {r["metric"].strip(): r["value"] for r in rows
                if wanted(r["case"]) and "vs synchronous" not in r["metric"]}
        total = part["wall time per tick (1 ms simulated)"]
        parts = (part["plant step and framework"] + part["controller system (WholeBodyController)"]
                 + part["planners and other project systems"])
        assert parts == pytest.approx(total, rel=1e-9)
        assert part["plant step and framework"] > 0.0  # nested time is not counted twice
        assert part["planners and other project systems"] > 0.0
        assert part["of which QP kernel WholeBodyControl.compute"] > 0.0
        if not pipelined:
            assert part["of which QP kernel WholeBodyControl.compute"] <= \
                part["controller system (WholeBodyController)"]
        assert part["real-time factor with the split timers"] == pytest.approx(1e3 / total,
                                                                              rel=1e-9)
        assert part["real-time factor (simulated / wall time)"] > 0.0  # untimed run
    ratios = {r["case"].split(",")[0]: r["value"] for r in rows
              if "pipelined QP vs synchronous" in r["metric"]}
    assert set(ratios) == {"stand", "walk", "run"} and all(v > 0.0 for v in ratios.values())


def test_eight_contact_points_give_the_same_torques(quick_results):
    """With 8 points per foot (corners plus edge midpoints, same support polygon) the QP
    has 32 more force variables and the standing torques stay within 0.5 N m of the
    4-corner controller's, without failures."""
    rows = quick_results[0]["benchmarks"]["scaling"]["rows"]
    tick = next(r for r in rows if r["metric"].startswith("controller tick, 4 points"))
    assert "(54 variables)" in tick["metric"] and "(86 variables)" in tick["metric"]
    assert next(r for r in rows if r["metric"].startswith("max |τ_4"))["value"] < 0.5
    assert next(r for r in rows if r["metric"].startswith("QP failures"))["value"] == 0.0
    assert any("loco_humanoid_no_arms" in r["case"] for r in rows)


def test_closed_loop_over_plant_alone_rows(quick_results):
    """Each of stand, walk and run reports ``closed loop / plant alone`` in its default
    mode and the other one (pipelined or synchronous): the median of the ratios of the
    untimed run's pieces, each piece's wall time per 1 ms tick over the plant alone's per
    step measured just before and after it, with the targets of the default modes."""
    import re

    from loco_drake.wbc.pipeline import resolve_pipelined

    rows = quick_results[0]["benchmarks"]["simulation"]["rows"]
    ratios = {r["case"]: r for r in rows if r["metric"] == "closed loop / plant alone"}
    piped_default = resolve_pipelined(None)  # pipelined with 2 or more cores
    names = {True: "default (pipelined)", False: "pipelined"}[piped_default], \
        {True: "synchronous", False: "default (synchronous)"}[piped_default]
    assert set(ratios) == {f"{kind}, {name}" for kind in ("stand", "walk", "run")
                           for name in names}
    for case, row in ratios.items():
        kind, mode = case.split(", ")
        rtf = next(r["value"] for r in rows
                   if r["metric"] == "real-time factor (simulated / wall time)"
                   and r["case"].split(",")[0] == kind
                   and ("pipelined QP" in r["case"]) == ("pipelined" in mode))
        tick, plant, low, high, count, pieces = re.match(
            r"([\d.]+) µs per tick over the plant alone's ([\d.]+) µs per step "
            r"\(median; ([\d.]+)–([\d.]+)\); median of (\d+) interleaved ratios "
            r"\[([\d., ]+)\]", row["note"]).groups()
        assert float(tick) == pytest.approx(1e3 / rtf, abs=0.05)
        assert float(low) <= float(plant) <= float(high)
        pieces = [float(x) for x in pieces.split(", ")]
        assert len(pieces) == int(count) >= 2
        assert row["value"] == pytest.approx(float(np.median(pieces)), abs=1e-3)
        assert all(x > 0.0 for x in pieces)
        if mode.startswith("default"):
            assert row["target"].startswith("≤ ") and isinstance(row["target_met"], bool)
