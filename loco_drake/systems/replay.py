"""Meshcat recording of a ``MultibodyPlant`` scene and its export as standalone HTML.

Usage::

    meshcat = Meshcat()          # local server on a free port, works offline
    visualizer = AddReplayVisualizer(builder, scene_graph, meshcat)
    ... build, simulate ...
    save_replay_html(visualizer, meshcat, out_dir / "replay.html")

The HTML file (``Meshcat.StaticHtml()``) embeds the scene and the animation; it loads the
Meshcat viewer script from the server's page, so no network access is needed to write it.
"""

from __future__ import annotations

from pathlib import Path

from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role

from loco_drake.tools.validation import check_positive

#: Default animation frame period [s] (64 frames per second).
REPLAY_PERIOD = 1.0 / 64.0


def AddReplayVisualizer(builder, scene_graph, meshcat: Meshcat,
                        publish_period: float = REPLAY_PERIOD,
                        prefix: str = "scene") -> MeshcatVisualizer:
    """Add an illustration-role ``MeshcatVisualizer`` that records while simulating.

    Recording starts immediately (frames are stored, not streamed); call
    :func:`save_replay_html` after the simulation.
    """
    params = MeshcatVisualizerParams()
    params.publish_period = check_positive("publish_period", publish_period)
    params.role = Role.kIllustration
    params.prefix = prefix
    visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)
    visualizer.StartRecording(set_transforms_while_recording=False)
    return visualizer


def set_replay_camera(meshcat: Meshcat, target=(0.0, 0.0, 0.8), distance: float = 3.0) -> None:
    """Point the viewer camera at ``target`` [m] from the front-left at ``distance`` [m]."""
    x, y, z = (float(c) for c in target)
    d = check_positive("distance", distance)
    meshcat.SetCameraPose([x + 0.8 * d, y + 0.6 * d, z + 0.3 * d], [x, y, z])


def save_replay_html(visualizer: MeshcatVisualizer, meshcat: Meshcat, path) -> Path:
    """Stop the recording, publish it into the scene and write ``meshcat.StaticHtml()``."""
    visualizer.StopRecording()
    visualizer.PublishRecording()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(meshcat.StaticHtml())
    return path
