"""replay.html of a standing run renders the robot in headless Chromium."""


import numpy as np
import pytest
from headless import CHROMIUM, screenshot

from loco_drake.experiments import run_experiment
from loco_drake.experiments.stand.experiment import STAND
from loco_drake.robots.ingest import robots_extra_installed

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


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (CI installs it)")
@pytest.mark.skipif(not robots_extra_installed(), reason="needs the robots extra")
def test_replay_html_of_a_talos_walk_shows_its_meshes(tmp_path):
    """Talos' visual meshes are STL files, which Drake's Meshcat does not draw: converted
    to OBJ they show in the replay of a short walk, many pixels away from the empty
    scene's, the robot's white shell and black limbs among them."""
    from pydrake.geometry import Meshcat

    from loco_drake.experiments.registry import get_experiment

    walk = get_experiment("walk")
    config = walk.make_config("flat", robot="talos", duration=0.2)
    metrics = run_experiment(walk, config, tmp_path / "run", html=True,
                             progress=False).metrics
    html = tmp_path / "run" / metrics["artifacts"]["html"]
    empty = tmp_path / "empty.html"
    empty.write_text(Meshcat().StaticHtml())
    shot = screenshot(html, tmp_path / "talos.png", tmp_path)
    blank = screenshot(empty, tmp_path / "empty.png", tmp_path)
    changed = np.linalg.norm(shot - blank, axis=2) > 60.0
    assert np.count_nonzero(changed) > 8000
    assert _colour_pixels(shot, (235, 235, 235), tol=25.0) - \
        _colour_pixels(blank, (235, 235, 235), tol=25.0) > 1000
    assert _colour_pixels(shot, (25, 25, 25), tol=25.0) > 1000
