"""Meshcat replay of a point-mass run: terrain, CoM, point feet, legs and footholds.

The scene is drawn once, then animated from logged arrays into a Meshcat recording that is
saved as a standalone HTML file (``Meshcat.StaticHtml()``; no network needed, Meshcat only
opens a local port). Frames are subsampled to ``fps`` so the file stays small.

Scene tree (all under ``/pointmass``): ``terrain``, ``com``, ``dcm``, ``foot_left``,
``foot_right``, ``leg_left``/``leg_right`` (unit boxes along z, scaled to the leg length and
shown only in stance), ``footholds_planned`` (black) and ``footholds_adjusted`` (red).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pydrake.geometry import Box, Meshcat, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix

from loco_drake.tools.validation import as_finite_array, check_positive

ROOT = "/pointmass"
_COM_RGBA = Rgba(0.15, 0.6, 0.2, 1.0)
_DCM_RGBA = Rgba(0.1, 0.3, 0.9, 0.8)
_FOOT_RGBA = (Rgba(0.85, 0.35, 0.1, 1.0), Rgba(0.1, 0.45, 0.85, 1.0))
_LEG_RGBA = Rgba(0.2, 0.2, 0.2, 1.0)
_PLANNED_RGBA = Rgba(0.0, 0.0, 0.0, 1.0)
_ADJUSTED_RGBA = Rgba(0.9, 0.1, 0.1, 1.0)
_GROUND_RGBA = Rgba(0.72, 0.66, 0.58, 1.0)
_LEG_WIDTH = 0.02  # [m]
_SIDES = ("left", "right")


def write_pointmass_replay(path, terrain, times, com, feet, contact, footholds_planned=None,
                           footholds_adjusted=None, dcm=None, meshcat: Meshcat | None = None,
                           fps: float = 30.0) -> Path:
    """Draw and animate a point-mass run in Meshcat and save it as a standalone HTML file.

    Args:
        path: HTML file to write (parents created).
        terrain: a :class:`~loco_drake.world.terrain.Terrain`.
        times: sample times [s], shape (T,), non-decreasing.
        com: CoM positions [m], shape (T, 3).
        feet: foot positions [m], shape (T, 6) (left xyz, right xyz).
        contact: stance flags, shape (T, 2) (> 0.5 means in stance).
        footholds_planned: preplanned footholds [m], shape (K, 3), or None.
        footholds_adjusted: adjusted/actual footholds [m], shape (K', 3), or None.
        dcm: DCM positions [m], shape (T, 3), or None.
        meshcat: an existing Meshcat to draw into (its ``/pointmass`` subtree and recording are
            replaced); a new one is created if None.
        fps: recording frame rate [1/s].

    Returns:
        The written path.
    """
    t = as_finite_array("times", times, (None,))
    n = t.size
    com = as_finite_array("com", com, (n, 3))
    feet = as_finite_array("feet", feet, (n, 6)).reshape(n, 2, 3)
    contact = as_finite_array("contact", contact, (n, 2)) > 0.5
    dcm = None if dcm is None else as_finite_array("dcm", dcm, (n, 3))
    planned = _points("footholds_planned", footholds_planned)
    adjusted = _points("footholds_adjusted", footholds_adjusted)
    fps = check_positive("fps", fps)

    meshcat = meshcat if meshcat is not None else Meshcat()
    meshcat.Delete(ROOT)
    meshcat.DeleteRecording()
    everything = np.vstack([com, feet.reshape(-1, 3)] + [p for p in (planned, adjusted, dcm)
                                                           if p is not None])
    _draw_terrain(meshcat, terrain, everything)
    _place_camera(meshcat, everything)
    _draw_static(meshcat, planned, adjusted, dcm is not None)
    _animate(meshcat, t, com, feet, contact, dcm, fps)

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(meshcat.StaticHtml())
    return path


def _points(name: str, value) -> np.ndarray | None:
    return None if value is None else as_finite_array(name, value, (None, 3))


def _draw_terrain(meshcat: Meshcat, terrain, points: np.ndarray, margin: float = 1.0) -> None:
    lo, hi = points[:, :2].min(axis=0) - margin, points[:, :2].max(axis=0) + margin
    x_range, y_range = (lo[0], hi[0]), (lo[1], hi[1])
    if terrain.is_piecewise_flat:
        for k, (center, size) in enumerate(terrain.boxes(x_range, y_range)):
            box_path = f"{ROOT}/terrain/box_{k}"
            meshcat.SetObject(box_path, Box(*size), _GROUND_RGBA)
            meshcat.SetTransform(box_path, RigidTransform(center))
        return
    vertices, faces = terrain.triangle_mesh(x_range, y_range, resolution=0.1)
    z = vertices[:, 2]
    s = (z - z.min()) / max(np.ptp(z), 1e-9)
    colors = np.outer([0.55, 0.50, 0.42], 1.0 - s) + np.outer([0.93, 0.88, 0.78], s)
    meshcat.SetTriangleColorMesh(f"{ROOT}/terrain", np.asfortranarray(vertices.T),
                                 np.asfortranarray(faces.T), np.asfortranarray(colors))


def _place_camera(meshcat: Meshcat, points: np.ndarray) -> None:
    """Look at the middle of the run from behind-left and above, far enough to see all."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    target = 0.5 * (lo + hi)
    distance = max(2.5, 1.0 * float(np.linalg.norm(hi - lo)))
    direction = np.array([-0.35, -0.85, 0.4])
    meshcat.SetCameraPose(target + distance * direction / np.linalg.norm(direction), target)


def _draw_static(meshcat: Meshcat, planned, adjusted, with_dcm: bool) -> None:
    meshcat.SetObject(f"{ROOT}/com", Sphere(0.06), _COM_RGBA)
    if with_dcm:
        meshcat.SetObject(f"{ROOT}/dcm", Sphere(0.03), _DCM_RGBA)
    for side, rgba in zip(_SIDES, _FOOT_RGBA):
        meshcat.SetObject(f"{ROOT}/foot_{side}", Sphere(0.025), rgba)
        meshcat.SetObject(f"{ROOT}/leg_{side}/bar", Box(_LEG_WIDTH, _LEG_WIDTH, 1.0), _LEG_RGBA)
    for name, pts, rgba, radius in (("footholds_planned", planned, _PLANNED_RGBA, 0.02),
                                    ("footholds_adjusted", adjusted, _ADJUSTED_RGBA, 0.015)):
        if pts is None:
            continue
        for k, p in enumerate(pts):
            marker = f"{ROOT}/{name}/{k}"
            meshcat.SetObject(marker, Sphere(radius), rgba)
            meshcat.SetTransform(marker, RigidTransform(p))


def _frame_indices(t: np.ndarray, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """Frame times [s] at ``fps`` over the log and the latest sample at or before each."""
    frames = t[0] + np.arange(int(np.floor((t[-1] - t[0]) * fps + 1e-9)) + 1) / fps
    idx = np.clip(np.searchsorted(t, frames + 1e-12, side="right") - 1, 0, t.size - 1)
    return frames, idx


def _leg_pose(com: np.ndarray, foot: np.ndarray) -> tuple[RigidTransform, float]:
    d = com - foot
    length = float(np.linalg.norm(d))
    rotation = RotationMatrix.MakeFromOneVector(d, 2) if length > 1e-6 else RotationMatrix()
    return RigidTransform(rotation, 0.5 * (com + foot)), max(length, 1e-3)


def _set_frame(meshcat: Meshcat, i: int, com, feet, contact, dcm, rec: float | None) -> None:
    """Pose every moving object at sample ``i`` (recorded at ``rec`` [s] unless None)."""
    meshcat.SetTransform(f"{ROOT}/com", RigidTransform(com[i]), rec)
    if dcm is not None:
        meshcat.SetTransform(f"{ROOT}/dcm", RigidTransform(dcm[i]), rec)
    for s, side in enumerate(_SIDES):
        meshcat.SetTransform(f"{ROOT}/foot_{side}", RigidTransform(feet[i, s]), rec)
        pose, length = _leg_pose(com[i], feet[i, s])
        meshcat.SetTransform(f"{ROOT}/leg_{side}", pose, rec)
        meshcat.SetProperty(f"{ROOT}/leg_{side}/bar", "scale", [1.0, 1.0, length], rec)
        meshcat.SetProperty(f"{ROOT}/leg_{side}", "visible", bool(contact[i, s]), rec)


def _animate(meshcat: Meshcat, t, com, feet, contact, dcm, fps: float) -> None:
    frames, idx = _frame_indices(t, fps)
    _set_frame(meshcat, 0, com, feet, contact, dcm, None)  # the static scene shows t[0]
    meshcat.StartRecording(frames_per_second=fps, set_visualizations_while_recording=False)
    for time_s, i in zip(frames, idx):
        _set_frame(meshcat, i, com, feet, contact, dcm, float(time_s - t[0]))
    meshcat.StopRecording()
    meshcat.PublishRecording()
