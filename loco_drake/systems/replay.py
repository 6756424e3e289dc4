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
from pydrake.visualization import VisualizationConfig

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import check_positive

#: Default animation frame period [s] (64 frames per second).
REPLAY_PERIOD = 1.0 / 64.0


def replay_visualization_config() -> VisualizationConfig:
    """Drake's ``VisualizationConfig`` of the replays: the illustration geometry at 64
    frames per second, nothing else (no proximity geometry, contacts or inertia)."""
    return VisualizationConfig(publish_period=REPLAY_PERIOD, publish_proximity=False,
                               publish_contacts=False, publish_inertia=False)


def check_replay_visualization(config: VisualizationConfig, name: str = "visualization"):
    """Raise :class:`ConfigError` unless ``config`` is one the replay can record: a
    positive ``publish_period`` and the illustration geometry only."""
    check_positive(f"{name}.publish_period", config.publish_period)
    if not config.publish_illustration:
        raise ConfigError(f"{name}.publish_illustration=False: the replay draws the "
                          "illustration geometry")
    for field in ("publish_proximity", "publish_contacts", "publish_inertia"):
        if getattr(config, field):
            raise ConfigError(f"{name}.{field}=True is not recorded in the replay (the "
                              "replay draws the illustration geometry; contact forces are "
                              "drawn by the experiments' own markers)")


def AddReplayVisualizer(builder, scene_graph, meshcat: Meshcat,
                        config: VisualizationConfig | None = None,
                        prefix: str = "scene") -> MeshcatVisualizer:
    """Add an illustration-role ``MeshcatVisualizer`` that records while simulating.

    ``config`` (Drake's ``VisualizationConfig``, default
    :func:`replay_visualization_config`) sets the frame period, the default colour, the
    alpha slider and whether the scene is cleared on initialization. Recording starts
    immediately (frames are stored, not streamed); call :func:`save_replay_html` after the
    simulation.
    """
    config = replay_visualization_config() if config is None else config
    check_replay_visualization(config)
    params = MeshcatVisualizerParams()
    params.publish_period = config.publish_period
    params.default_color = config.default_illustration_color
    params.delete_on_initialization_event = config.delete_on_initialization_event
    params.enable_alpha_slider = config.enable_alpha_sliders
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
