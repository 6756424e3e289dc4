"""The benchmark command: results files, row protocol, discovery (no timed assertions)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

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
