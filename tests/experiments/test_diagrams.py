"""Committed diagrams are regenerated from the real diagrams and must be current."""

import shutil
from pathlib import Path

import pytest

from loco_drake.experiments import experiment_names
from loco_drake.experiments.diagrams import default_path, diagram_svg

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz 'dot' not installed")
@pytest.mark.parametrize("name", experiment_names())
def test_committed_diagram_is_current(name):
    """diagrams/<name>.svg of every registered experiment equals a fresh rendering (run
    `loco-drake diagram NAME`)."""
    committed = ROOT / default_path(name)
    assert committed.exists(), f"{committed} is missing: run `loco-drake diagram {name}`"
    assert committed.read_text() == diagram_svg(name), (
        f"{committed} is stale: run `loco-drake diagram {name}`")
