"""Every way a run can go wrong ends in one line and an untouched or complete result.

Each test reproduces one failure a user met before the experiment layer existed and checks
the behaviour that replaced it. The command line runs in a subprocess, as a user runs it.
"""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

PYTHON = [sys.executable, "-m", "loco_drake.cli"]
STAND = ["stand", "--no-html"]


def _cli(*argv, timeout=300):
    return subprocess.run([*PYTHON, *argv], capture_output=True, text=True, timeout=timeout,
                          check=False)


def _python(code: str, timeout=300):
    """Run ``code`` (which ends in the CLI's ``main``) in a fresh interpreter."""
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=timeout, check=False)


def _one_error_line(proc, prefix="loco-drake: error:"):
    lines = [line for line in proc.stderr.splitlines() if line.startswith("loco-drake:")]
    assert len(lines) == 1 and lines[0].startswith(prefix), proc.stderr
    assert "Traceback" not in proc.stderr, proc.stderr
    return lines[0]


def _leftovers(folder):
    """Temporary or backup directories a run left beside its result."""
    return [p.name for p in folder.iterdir() if p.name.startswith(".")]


@pytest.fixture(scope="module")
def previous(tmp_path_factory):
    """A finished stand result with a replay, to be rerun into."""
    folder = tmp_path_factory.mktemp("rerun")
    out = folder / "stand"
    proc = _cli("stand", "--duration", "0.05", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert (out / "replay.html").exists()
    return out


def test_rerun_replaces_the_whole_result(previous, tmp_path):
    """1a. A rerun into an existing --out replaces it as a whole: the old run's replay.html
    does not stay beside the new metrics of a run without a replay."""
    out = tmp_path / "stand"
    subprocess.run(["cp", "-r", str(previous), str(out)], check=True)
    proc = _cli(*STAND, "--duration", "0.03", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["sim_time_s"] == pytest.approx(0.03, abs=0.006)
    assert metrics["artifacts"]["html"] is None and not (out / "replay.html").exists()
    written = {metrics["artifacts"]["log"], "metrics.json", *metrics["artifacts"]["plots"]}
    assert {p.name for p in out.iterdir()} == written
    assert _leftovers(tmp_path) == []


def test_sigint_while_results_are_written_leaves_the_previous_result(previous, tmp_path):
    """1b/7. SIGINT while the plots are being written: one line ``interrupted``, exit 130,
    the previous result byte for byte, no temporary directory left."""
    out = tmp_path / "stand"
    subprocess.run(["cp", "-r", str(previous), str(out)], check=True)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    proc = _python(f"""
        import os, signal, sys
        import loco_drake.plotting as plotting
        real = plotting.plot_signals
        def interrupted(path, *args, **kwargs):
            real(path, *args, **kwargs)            # one PNG is on disk ...
            os.kill(os.getpid(), signal.SIGINT)     # ... when the user hits Ctrl-C
        plotting.plot_signals = interrupted
        from loco_drake.cli import main
        sys.exit(main({[*STAND, "--duration", "0.03", "--out", str(out)]!r}))
    """)
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr.strip().splitlines()[-1] == "interrupted"
    assert "Traceback" not in proc.stderr
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert _leftovers(tmp_path) == []


def test_sigint_during_the_simulation(tmp_path):
    """7. SIGINT while simulating: ``interrupted``, exit 130, nothing written."""
    out = tmp_path / "stand"
    proc = subprocess.Popen([*PYTHON, *STAND, "--duration", "60", "--out", str(out)],
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    line = ""
    while "%" not in line and time.monotonic() < deadline:  # the simulation has started
        line = proc.stderr.readline()
    proc.send_signal(signal.SIGINT)
    rest = proc.communicate(timeout=60)[1]
    assert proc.returncode == 130, rest
    assert rest.strip().splitlines()[-1] == "interrupted" and "Traceback" not in rest
    assert not out.exists() and os.listdir(tmp_path) == []


@pytest.mark.parametrize("kind", ["file", "below-a-file"])
def test_out_that_cannot_be_written_fails_before_simulating(tmp_path, kind):
    """2. --out naming a file, or a directory that cannot be created: one line naming
    --out, exit 2, within seconds (nothing is simulated)."""
    blocker = tmp_path / "taken"
    blocker.write_text("a file\n")
    out = blocker if kind == "file" else blocker / "result"
    start = time.monotonic()
    proc = _cli(*STAND, "--duration", "5", "--out", str(out))
    assert proc.returncode == 2
    assert "--out=" in _one_error_line(proc)
    assert time.monotonic() - start < 30
    assert blocker.read_text() == "a file\n"


@pytest.mark.parametrize("text, named", [
    ("k_xi: [1, 2\n", "invalid YAML: line 2"),         # YAML syntax error
    ("k_xi: fast\n", "k_xi='fast'"),                   # a string where a number belongs
    ("push:\n  force: strong\n", "push.force"),        # the same in a nested config
    ("k_xi: .nan\n", "k_xi"),                          # NaN
    ("fall_heigth: 0.5\n", "fall_heigth"),             # a misspelt field
    ("simulation:\n  plant:\n    discrete_contact_approximation: magic\n",
     "discrete_contact_approximation"),
])
def test_bad_scenario_yaml_is_one_named_line(tmp_path, text, named):
    """3/9. A scenario YAML with a syntax error, a wrong type, NaN or an unknown field:
    exit 2, one line naming the file and the field."""
    path = tmp_path / "mine.yaml"
    path.write_text(text)
    proc = _cli(*STAND, "--config", str(path), "--out", str(tmp_path / "out"))
    assert proc.returncode == 2
    line = _one_error_line(proc)
    assert str(path) in line and named in line


def test_missing_scenario_yaml_is_one_line(tmp_path):
    """3. A --config file that does not exist: one line naming it, exit 2."""
    proc = _cli(*STAND, "--config", str(tmp_path / "absent.yaml"))
    assert proc.returncode == 2
    assert "absent.yaml" in _one_error_line(proc)


def test_diverging_simulation_writes_complete_metrics(tmp_path):
    """5. A 1e9 N push makes the plant's solver fail: one line, exit 1, and a complete
    metrics.json with completed=false, the failure's message and time."""
    out = tmp_path / "push"
    proc = _cli(*STAND, "--push-force", "1e9", "--duration", "1.3", "--out", str(out))
    assert proc.returncode == 1, proc.stderr
    assert "failed at t=" in _one_error_line(proc, "loco-drake: simulation failed")
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["completed"] is False
    assert metrics["failure"]["message"] and 1.0 <= metrics["failure"]["time_s"] <= 1.3
    for key in ("command", "scenario", "robot", "sim_time_s", "fell", "qp", "artifacts"):
        assert key in metrics
    assert metrics["fell"] is True


def test_killed_controller_worker_is_one_line(tmp_path):
    """6. The pipelined controller's worker killed mid-run: one line, exit 1, metrics
    with completed=false."""
    out = tmp_path / "stand"
    proc = _python(f"""
        import multiprocessing, os, signal, sys, threading, time
        import loco_drake.experiments.progress as progress
        simulating = threading.Event()
        real_update = progress.ProgressBar.update
        def update(self, value):                                 # the first chunk is done:
            simulating.set()                                     # the worker has answered
            real_update(self, value)
        progress.ProgressBar.update = update
        def kill_worker():
            simulating.wait()
            time.sleep(1.0)                                      # mid-run
            for child in multiprocessing.active_children():
                os.kill(child.pid, signal.SIGKILL)
        threading.Thread(target=kill_worker, daemon=True).start()
        from loco_drake.cli import main
        sys.exit(main({[*STAND, "--pipelined", "--duration", "30", "--out", str(out)]!r}))
    """)
    assert proc.returncode == 1, proc.stderr
    assert "worker" in _one_error_line(proc, "loco-drake: simulation failed")
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["completed"] is False and "worker" in metrics["failure"]["message"]


def test_duration_has_a_named_maximum():
    """8. --duration 1e9 is rejected at once with the documented maximum."""
    proc = _cli(*STAND, "--duration", "1e9")
    assert proc.returncode == 2
    assert "duration=1000000000.0 exceeds the maximum of 3600 s" in _one_error_line(proc)
