"""Tests of the thesis-style plots: files are written and are real PNG images."""

import numpy as np
import pytest
from matplotlib.image import imread

from loco_drake.errors import ConfigError
from loco_drake.plotting import (
    plot_dcm_ecmp_tracking,
    plot_pointmass_3d,
    plot_signals,
    plot_task_residuals,
)
from loco_drake.world.terrain import Terrain

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _check_png(path, min_bytes=10_000):
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC
    assert len(data) > min_bytes
    img = imread(path)
    assert img.shape[0] > 300 and img.shape[1] > 500
    assert img[..., :3].std() > 0.02  # not a blank canvas


def _walk(T=200, seed=0):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 4, T)
    xi_des = np.c_[0.3 * t, 0.1 * np.sin(2 * np.pi * t), 0.8 + 0.0 * t]
    xi = xi_des + 0.01 * rng.normal(size=(T, 3))
    return t, xi_des, xi


def test_dcm_ecmp_tracking_png(tmp_path):
    """The DCM/eCMP tracking figure is a non-trivial PNG and accepts labelled intervals."""
    t, xi_des, xi = _walk()
    ecmp_des = xi_des - [0.0, 0.0, 0.8]
    path = plot_dcm_ecmp_tracking(tmp_path / "a" / "dcm.png", t, xi_des, xi, ecmp_des,
                                  ecmp_des + 0.02, title="test",
                                  shaded_intervals=[(1.0, 2.0), (2.5, 2.6, "push")])
    assert path.exists()
    _check_png(path)


def test_plot_signals_png_and_errors(tmp_path):
    """plot_signals draws 1-D and 3-column series; a wrong length raises ConfigError."""
    t, _, xi = _walk()
    path = plot_signals(tmp_path / "s.png", t, {"force_des": np.sin(t), "force": xi},
                        "force [N]", shaded_intervals=[(1, 2)])
    _check_png(path)
    with pytest.raises(ConfigError, match="series 'bad'"):
        plot_signals(tmp_path / "bad.png", t, {"bad": np.zeros(3)}, "x [m]")


def test_pointmass_3d_png(tmp_path):
    """The 3-D terrain view with CoM, DCM and both foothold sets is a non-trivial PNG."""
    x = np.linspace(0, 6, 150)
    terrain = Terrain.crater()
    com = np.c_[x, 0.1 * np.sin(3 * x), terrain.height(x, 0 * x) + 0.8]
    feet = np.c_[np.arange(0, 6, 0.3), np.tile([0.1, -0.1], 10), np.zeros(20)]
    feet[:, 2] = terrain.height(feet[:, 0], feet[:, 1])
    path = plot_pointmass_3d(tmp_path / "3d.png", terrain, com, com + 0.05, feet, feet + 0.03)
    _check_png(path)


def test_task_residuals_png_with_failed_ticks_and_shape_errors(tmp_path):
    """The QP task-residual figure draws stance, swing and flight samples (failed QPs, -1,
    as gaps) and names a wrongly shaped input."""
    t = np.linspace(0.0, 2.0, 400)
    rng = np.random.default_rng(3)
    residuals = np.abs(rng.normal(10.0, 3.0, (t.size, 6)))
    residuals[50:55] = -1.0  # failed QPs
    contact = np.c_[np.sin(6 * t) > 0, np.sin(6 * t + 2) > 0].astype(float)
    path = plot_task_residuals(tmp_path / "r.png", t, residuals, contact,
                               shaded_intervals=[(0.5, 0.7, "push")])
    _check_png(path)
    with pytest.raises(ConfigError, match="residuals has shape"):
        plot_task_residuals(tmp_path / "bad.png", t, residuals[:, :5], contact)
    with pytest.raises(ConfigError, match="contact has shape"):
        plot_task_residuals(tmp_path / "bad.png", t, residuals, contact[:10])
