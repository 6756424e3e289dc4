"""The loco-drake command line: exit codes and one-line errors."""

import json
import subprocess
import sys

import pytest

from loco_drake.cli import main


def test_pointmass_walk_writes_metrics_and_replay(tmp_path, capsys):
    """`pointmass walk` exits 0 and writes metrics, plots and replay.html."""
    code = main(["pointmass", "walk", "--scenario", "flat", "--duration", "1.5",
                 "--out", str(tmp_path)])
    assert code == 0
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["sim_time_s"] == pytest.approx(1.5, abs=0.01)
    assert (tmp_path / "replay.html").stat().st_size > 100_000
    assert "fell=False" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [
    ["pointmass", "walk", "--scenario", "moon"],
    ["pointmass", "walk", "--duration", "-1"],
    ["pointmass", "walk", "--duration", "nan"],
    ["diagram", "nonexistent"],
    ["pointmass", "hop"],
    ["walk", "--scenario", "moon"],
    ["walk", "--robot", "/nonexistent/robot.yaml"],
    ["walk", "--push-force", "nan"],
    ["stand", "--robot", "nope"],
    ["stand", "--push-direction", "z", "--duration", "0.1"],
    ["run", "--speed", "-1"],
    ["run", "--speed", "50"],
    ["pointmass", "run", "--scenario", "moon"],
])
def test_bad_input_prints_one_line_and_exits_2(argv):
    """Bad input: exit code 2, a single line on stderr, no traceback."""
    proc = subprocess.run([sys.executable, "-m", "loco_drake.cli", *argv],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("loco-drake: error:"), proc.stderr
    assert "Traceback" not in proc.stderr


def test_scenarios_lists_every_scenario(capsys):
    """`loco-drake scenarios` names each point-mass walking scenario."""
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    for name in ("flat", "push", "crater"):
        assert f"--scenario {name}" in out


def _subcommands(parser, prefix=()):
    """Every leaf command of ``parser`` as its argv prefix."""
    import argparse

    actions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not actions:
        yield list(prefix)
        return
    for name, sub in actions[0].choices.items():
        yield from _subcommands(sub, (*prefix, name))


def test_every_command_prints_its_help(capsys):
    """`--help` of every command and subcommand exits 0 with its usage line."""
    from loco_drake.cli import build_parser

    commands = list(_subcommands(build_parser()))
    assert ["run"] in commands and ["pointmass", "run"] in commands
    for argv in commands:
        with pytest.raises(SystemExit) as exit_info:
            main([*argv, "--help"])
        assert exit_info.value.code == 0, argv
        assert f"usage: loco-drake {' '.join(argv)}" in capsys.readouterr().out, argv
