"""Every command of the README's command line runs as written (short durations)."""

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def _loco(args, tmp_path):
    """Run ``loco-drake ARGS`` as a user would; return the completed process."""
    proc = subprocess.run([sys.executable, "-m", "loco_drake.cli", *args], cwd=tmp_path,
                          capture_output=True, text=True, timeout=900, check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc


def test_readme_lists_the_commands_tested_here():
    """The README's command-line block names each command this file runs."""
    for command in ("loco-drake walk", "loco-drake stand", "loco-drake run",
                    "loco-drake pointmass walk", "loco-drake pointmass run",
                    "loco-drake diagram", "loco-drake scenarios", "python -m benchmarks"):
        assert command in README, command


@pytest.mark.parametrize("args, metric", [
    (["walk", "--duration", "1.0", "--no-html"], "dcm_error_rms_m"),
    (["stand", "--duration", "0.5", "--push-force", "50", "--push-time", "0.1",
      "--no-html"], "com_error_end_m"),
    (["stand", "--duration", "0.5", "--no-html", "--pipelined"], "controller_pipelined"),
    (["stand", "--duration", "0.5", "--no-html", "--synchronous"], "controller_pipelined"),
    (["run", "--duration", "0.6", "--no-html"], "flight_fraction"),
    (["pointmass", "walk", "--scenario", "crater", "--duration", "1.0", "--no-html"],
     "foothold_error_final_m"),
    (["pointmass", "run", "--scenario", "flat", "--duration", "1.0", "--no-html"],
     "apex_error_max_m"),
])
def test_simulating_command_writes_metrics(args, metric, tmp_path):
    """Each simulating command exits 0 and writes metrics.json with its key figures."""
    out = tmp_path / "out"
    _loco([*args, "--out", str(out)], tmp_path)
    metrics = json.loads((out / "metrics.json").read_text())
    assert metric in metrics and "realtime_factor" in metrics
    from loco_drake.wbc.pipeline import resolve_pipelined

    if "--pipelined" in args:
        assert metrics["controller_pipelined"] is True
    elif "--synchronous" in args:
        assert metrics["controller_pipelined"] is False
    elif "controller_pipelined" in metrics:  # walk, stand, run: pipelined with >= 2 cores
        assert metrics["controller_pipelined"] is resolve_pipelined(None)


@pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz 'dot' not installed")
@pytest.mark.parametrize("name", ["walk", "stand", "run", "pointmass-walk", "pointmass-run"])
def test_diagram_command_writes_svg(name, tmp_path):
    """`loco-drake diagram NAME --out FILE` writes an SVG."""
    svg = tmp_path / f"{name}.svg"
    _loco(["diagram", name, "--out", str(svg)], tmp_path)
    assert svg.read_text().lstrip().startswith(("<?xml", "<svg"))


def test_scenarios_command_lists_all_families(tmp_path):
    """`loco-drake scenarios` lists walking, running and point-mass scenarios."""
    out = _loco(["scenarios"], tmp_path).stdout
    for family in ("walk --scenario", "run --scenario", "pointmass walk --scenario",
                   "pointmass run --scenario", "stand"):
        assert family in out, family


def test_readme_scenario_names_exist():
    """Every scenario named in the README's tables is a real scenario."""
    from loco_drake.experiments import experiment_names, get_experiment

    section = README[README.index("### Scenarios"):README.index("## metrics.json")]
    walking = re.findall(r"^\| `([a-z-]+)`(?: \(default\))? \|", section, re.MULTILINE)
    assert walking, "no scenario table found"
    known = set().union(*(get_experiment(name).presets() for name in experiment_names()))
    for name in walking:
        assert name in known, name
