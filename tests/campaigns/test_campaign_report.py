"""``python -m benchmarks.campaign_report``: the robustness report from campaign summaries."""

import json

from benchmarks.campaign_report import main


def _push_summary(scale):
    return {"context": {"experiment": "walk"}, "workers": 2, "wall_time_s": 120.0,
            "counts": {"cases": 8, "survived": 4, "errors": 0, "ran": 8, "resumed": 0},
            "boundaries": [{"angle_deg": a, "phase": 0.4, "push_duration_s": 0.1,
                            "survived_n": scale * (a + 100), "failed_n": scale * (a + 110)}
                           for a in (0.0, 90.0)]}


def test_the_report_tables_both_maps_and_the_monte_carlo(tmp_path):
    """Both maps' boundaries side by side per direction and phase, the Monte-Carlo
    survival rate and error distribution, the comparison PNG and the copied summaries."""
    folders = {}
    for name, summary in (("map", _push_summary(1.0)), ("twin", _push_summary(0.5))):
        folders[name] = tmp_path / name
        folders[name].mkdir()
        (folders[name] / "summary.json").write_text(json.dumps(summary))
    mc = tmp_path / "mass-errors"
    mc.mkdir()
    (mc / "summary.json").write_text(json.dumps({
        "workers": 2, "wall_time_s": 60.0, "survival_rate": 0.97,
        "counts": {"cases": 100, "survived": 97, "errors": 0, "ran": 100, "resumed": 0},
        "metrics": {"dcm_error_rms_m": {"count": 100, "median": 0.005, "p95": 0.008,
                                        "max": 0.01}},
        "spec": {"distributions": {"errors.mass_scale": {"kind": "uniform", "low": 0.9,
                                                         "high": 1.1}}}}))
    (mc / "monte_carlo_errors.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    out = tmp_path / "report"
    assert main(["--map", str(folders["map"]), "--twin", str(folders["twin"]),
                 "--random", str(mc), "--out", str(out)]) == 0
    text = (out / "results.md").read_text()
    assert "| 0° forward (+x) | 0.4 | 100 / 110 | 50 / 55 |" in text
    assert "| 90° left (+y) | 0.4 | 190 / 200 | 95 / 100 |" in text
    assert "survival rate 97.0 %" in text and "median 0.0050" in text
    assert "`errors.mass_scale` ~ U(0.9, 1.1)" in text
    assert (out / "walk_push_map.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "walk_push_map_twin.summary.json").exists()
