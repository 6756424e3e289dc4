"""replay.html of a standing run renders the robot in headless Chromium."""


import numpy as np
import pytest
from headless import CHROMIUM, screenshot

from loco_drake.experiments import run_experiment
from loco_drake.experiments.stand.experiment import STAND

#: Link colours of the bundled humanoid's legs (left blue, right orange), RGB 0-255.
LEG_COLOURS = ((51, 102, 191), (230, 128, 38))


def _colour_pixels(image: np.ndarray, rgb, tol: float = 45.0) -> int:
    return int(np.sum(np.linalg.norm(image - np.asarray(rgb, dtype=float), axis=2) < tol))


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (CI installs it)")
def test_replay_html_draws_the_robot(tmp_path):
    """A short standing run writes replay.html; its Chromium screenshot differs clearly from
    that of an empty Meshcat scene and shows both leg colours of the robot (which the empty
    scene lacks)."""
    from pydrake.geometry import Meshcat

    metrics = run_experiment(STAND, STAND.make_config(duration=0.2), tmp_path / "run",
                             html=True, progress=False).metrics
    html = tmp_path / "run" / metrics["artifacts"]["html"]
    assert html.exists() and html.stat().st_size > 10_000
    empty = tmp_path / "empty.html"
    empty.write_text(Meshcat().StaticHtml())
    shot = screenshot(html, tmp_path / "replay.png", tmp_path)
    blank = screenshot(empty, tmp_path / "empty.png", tmp_path)
    assert shot.shape == blank.shape == (600, 800, 3)
    assert np.mean(np.abs(shot - blank)) > 5.0
    for rgb in LEG_COLOURS:
        assert _colour_pixels(shot, rgb) > 400, rgb
        assert _colour_pixels(blank, rgb) < 200, rgb
