"""The comparison of push maps (a map beside its expect-fall twin)."""

import numpy as np

from loco_drake.campaigns.plots import compare_push_maps, push_map_comparison

PNG = b"\x89PNG\r\n\x1a\n"


def _summary(scale):
    return {"context": {"experiment": "walk"}, "boundaries": [
        {"angle_deg": a, "phase": p, "push_duration_s": 0.1, "survived_n": scale * (a + 100),
         "failed_n": scale * (a + 110)} for a in (0.0, 90.0, 180.0, 270.0)
        for p in (0.1, 0.4)]}


def test_compare_push_maps_writes_one_panel_per_phase(tmp_path):
    """Two campaigns, two phases: two polar axes, each with both closed boundaries at the
    survived forces of its phase; written as a PNG."""
    campaigns = {"on": _summary(1.0), "off": _summary(0.5)}
    fig = push_map_comparison(campaigns)
    axes = [ax for ax in fig.axes if ax.name == "polar"]
    assert len(axes) == 2
    for ax in axes:
        lines = ax.get_lines()
        assert [line.get_label() for line in lines] == ["on", "off"]
        for line, scale in zip(lines, (1.0, 0.5)):
            radius = np.asarray(line.get_ydata())
            np.testing.assert_allclose(radius, scale * np.array([100, 190, 280, 370, 100]))
    path = compare_push_maps(tmp_path / "maps.png", campaigns)
    assert path.read_bytes()[:8] == PNG
