"""Tests of the Meshcat replay of point-mass runs."""

import base64
import re

import numpy as np
import pytest
from pydrake.geometry import Meshcat

from loco_drake.errors import ConfigError
from loco_drake.systems.pointmass_meshcat import _frame_indices, write_pointmass_replay
from loco_drake.world.terrain import Terrain


@pytest.fixture(scope="module")
def meshcat():
    return Meshcat()


def _walk_log(duration=4.0, rate=200.0):
    t = np.arange(0.0, duration + 1e-9, 1.0 / rate)
    step = np.floor(t / 0.5)
    com = np.c_[0.6 * t, 0.05 * np.sin(2 * np.pi * t), 0.8 + 0 * t]
    feet = np.c_[0.3 * (step + step % 2), 0.1 + 0 * t, 0 * t,
                 0.3 * (step + 1 - step % 2), -0.1 + 0 * t, 0 * t]
    contact = np.c_[step % 2 == 0, step % 2 == 1].astype(float)
    return t, com, feet, contact


def _commands(html: str) -> list[bytes]:
    """The msgpack command blobs embedded in a Meshcat static HTML page."""
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return [base64.b64decode(b) for b in blobs]


def test_frame_indices_subsample_to_fps():
    """Frames are spaced 1/fps over the log and each uses the last sample at or before it."""
    t = np.arange(0.0, 10.0 + 1e-9, 0.001)
    frames, idx = _frame_indices(t, 30.0)
    assert frames.size == 301
    np.testing.assert_allclose(np.diff(frames), 1 / 30.0, atol=1e-12)
    assert np.all(t[idx] <= frames + 1e-12) and np.all(frames - t[idx] < 0.001 + 1e-12)


def test_replay_crater_html_contains_animation(tmp_path, meshcat):
    """A crater replay writes one HTML page holding the scene and one animation of the CoM,
    feet and scaled legs."""
    t, com, feet, contact = _walk_log()
    path = write_pointmass_replay(tmp_path / "r" / "replay.html", Terrain.crater(), t, com,
                                  feet, contact, footholds_planned=feet[::100, :3],
                                  footholds_adjusted=feet[::100, :3] + 0.02, dcm=com + 0.05,
                                  meshcat=meshcat)
    html = path.read_text()
    assert html.lstrip().lower().startswith("<!doctype html") or "<html" in html[:500]
    cmds = _commands(html)
    animations = [c for c in cmds if b"set_animation" in c]
    assert len(animations) == 1
    for needle in (b"/pointmass/com", b"/pointmass/dcm", b"/pointmass/foot_right",
                   b"/pointmass/leg_left/bar", b"scale", b"visible"):
        assert needle in animations[0], needle
    assert any(b"/pointmass/terrain" in c for c in cmds)
    assert any(b"/pointmass/footholds_adjusted/1" in c for c in cmds)
    assert len(html) < 5_000_000  # light: the page is dominated by the viewer code


def test_replay_stepping_stones_and_own_meshcat(tmp_path):
    """Stones are drawn as boxes; without a given Meshcat one is created."""
    t, com, feet, contact = _walk_log(duration=1.0)
    stones = Terrain.stepping_stones([[0, 0.1, 0], [0.6, -0.1, 0.05]], [[0.15, 0.1]] * 2)
    path = write_pointmass_replay(tmp_path / "stones.html", stones, t, com, feet, contact)
    cmds = _commands(path.read_text())
    assert any(b"/pointmass/terrain/box_2" in c for c in cmds)  # 2 stones + base plane
    assert not any(b"/pointmass/dcm" in c for c in cmds)


def test_replay_rejects_bad_shapes(tmp_path, meshcat):
    """Logs of mismatched length raise ConfigError naming the array."""
    t, com, feet, contact = _walk_log(duration=1.0)
    with pytest.raises(ConfigError, match="feet"):
        write_pointmass_replay(tmp_path / "x.html", Terrain.flat(), t, com, feet[:-1], contact,
                               meshcat=meshcat)
