"""``--meshcat``: the run is shown live in Drake's Meshcat, and still replayed to HTML."""

import json
import subprocess
import sys

from loco_drake.experiments import run_experiment
from loco_drake.experiments.stand.experiment import STAND


def test_cli_prints_the_meshcat_address_and_writes_the_replay(tmp_path):
    """`stand --meshcat` prints the viewer's address on stderr, exits 0 and still writes
    replay.html."""
    out = tmp_path / "stand"
    proc = subprocess.run([sys.executable, "-m", "loco_drake.cli", "stand", "--meshcat",
                           "--duration", "0.05", "--out", str(out)],
                          capture_output=True, text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "Meshcat: http://" in proc.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["artifacts"]["html"] == "replay.html"


def test_live_meshcat_receives_transforms_while_simulating():
    """With a live Meshcat the robot's poses are sent while simulating (the pelvis has a
    transform); a Meshcat that only records has none until the recording is published."""
    from pydrake.geometry import Meshcat
    from pydrake.systems.analysis import Simulator

    pelvis = "/drake/scene/loco_humanoid/pelvis"
    config = STAND.make_config(duration=0.05)
    live = Meshcat()
    result = run_experiment(STAND, config, None, html=False, progress=False, meshcat=live)
    assert result.completed and len(live._GetPackedTransform(pelvis)) > 0
    recording = Meshcat()
    built = STAND.build(config, recording)
    simulator = Simulator(built.diagram)
    simulator.AdvanceTo(0.05)
    assert len(recording._GetPackedTransform(pelvis)) == 0
