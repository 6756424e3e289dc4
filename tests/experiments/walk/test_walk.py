"""Whole-body DCM walking of the humanoid in closed loop (thesis ch. 5 in the ch. 4 QP)."""

import base64
import json
import re

import numpy as np
import pytest
from headless import CHROMIUM, screenshot

from loco_drake.errors import ConfigError
from loco_drake.experiments import run_experiment
from loco_drake.experiments.config import apply_settings
from loco_drake.experiments.walk.diagram import MakeWalkingDiagram
from loco_drake.experiments.walk.experiment import WALK


def _walk(preset: str, settings: dict | None = None):
    """The ``preset`` with the fields named by dotted paths in ``settings`` replaced."""
    return apply_settings(WALK.make_config(preset), settings or {})


@pytest.fixture(scope="module")
def short_flat_walk(tmp_path_factory):
    """A 4-step flat walk with its outputs (replay included)."""
    out = tmp_path_factory.mktemp("walk_flat")
    metrics = run_experiment(WALK, _walk("flat", {"footsteps.num_steps": 6}), out, html=True,
                             progress=False).metrics
    return out, metrics


def test_short_flat_walk_meets_the_walking_bounds(short_flat_walk):
    """4 steps: no fall, every step completed, no QP failure, DCM error rms ≤ 2 cm,
    final pelvis within 5 cm of where the plan ends, feet land within 3 cm of their targets."""
    _, m = short_flat_walk
    assert m["fell"] is False
    assert m["steps_completed"] == m["steps_planned"] == 4
    assert m["qp"]["failures"] == 0
    assert m["dcm_error_rms_m"] <= 0.02
    assert m["final_pelvis_error_m"] <= 0.05
    assert m["foothold_error_max_m"] <= 0.03


def test_short_flat_walk_reports_which_tasks_the_qp_gave_way_on(short_flat_walk):
    """The QP task residuals of the walk: the CoM force is met within 5 % of the weight in
    the median, and the stance feet (weight 1e4) hold far better than the swing feet
    (weight 1e2) track."""
    from loco_drake.robots.config import load_robot_config
    from loco_drake.wbc.model import ControllerModel

    _, m = short_flat_walk
    r = m["qp_task_residuals"]
    assert all(v["median"] is not None and v["p95"] >= v["median"] >= 0.0 for v in r.values())
    model = ControllerModel(load_robot_config(m["robot"]))
    assert r["com_force_N"]["median"] < 0.05 * model.mass * model.gravity
    assert r["stance_foot_mps2"]["p95"] < r["swing_foot_mps2"]["median"]


def test_walk_writes_its_artifacts(short_flat_walk):
    """metrics.json, the Fig. 5.13-style plot, the log and the replay are written."""
    out, _ = short_flat_walk
    written = json.loads((out / "metrics.json").read_text())
    assert written["command"] == "walk"
    for plot in written["artifacts"]["plots"]:
        assert (out / plot).stat().st_size > 10_000
    assert (out / "replay.html").stat().st_size > 500_000
    log = np.load(out / "log.npz")
    assert log["dcm"].shape[1] == 3 and log["t"].size > 100


def test_controller_outputs_have_no_direct_feedthrough():
    """The QP controller publishes from state (discrete updates); the planner's footholds
    come from its replans (state), while its CoM force uses each tick's CoM state."""
    built = MakeWalkingDiagram(_walk("flat", {"footsteps.num_steps": 6}))
    assert not built.controller.HasAnyDirectFeedthrough()
    planner = built.planner
    footholds = planner.GetOutputPort("footholds").get_index()
    assert not any(planner.HasDirectFeedthrough(i, footholds)
                   for i in range(planner.num_input_ports()))
    assert planner.HasDirectFeedthrough(planner.GetInputPort("com_state").get_index(),
                                        planner.GetOutputPort("com_force_desired").get_index())


@pytest.mark.parametrize("overrides, match", [
    ({"footsteps.step_time": -0.8}, "footsteps.step_time=-0.8"),
    ({"footsteps.kind": "hop"}, "footsteps.kind='hop'"),
    ({"footsteps.velocity_segments": [[0.0, float("nan"), 0.0, 0.0]]},
     "footsteps.velocity_segments\\[0\\]"),
    ({"footsteps.step_length": 2.0}, "step"),
])
def test_bad_walks_are_rejected(overrides, match):
    """Negative times, unknown kinds, NaN commands and steps beyond the model's reach raise
    ConfigError naming the problem."""
    with pytest.raises(ConfigError, match=match):
        MakeWalkingDiagram(_walk("flat", overrides))


#: Marker colours (RGB 0-255): planned footholds (black), adjusted footholds (red).
MARKER_COLOURS = {"planned": (26, 26, 26), "adjusted": (230, 26, 26)}
#: Leg colours of the bundled humanoid (left blue, right orange).
LEG_COLOURS = ((51, 102, 191), (230, 128, 38))


def _pixels(image, rgb, tol=40.0):
    return int(np.sum(np.linalg.norm(image - np.asarray(rgb, dtype=float), axis=2) < tol))


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (CI installs it)")
def test_replay_draws_robot_and_markers(short_flat_walk, tmp_path):
    """In headless Chromium the walk's replay shows the robot's legs and the foothold
    markers, none of which an empty Meshcat scene has; the HTML holds every marker path."""
    from pydrake.geometry import Meshcat

    out, _ = short_flat_walk
    html = (out / "replay.html")
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)",
                       html.read_text())
    commands = b"".join(base64.b64decode(b) for b in blobs)
    for name in ("com", "dcm", "vrp", "ecmp", "planned/3", "adjusted/3", "force/left"):
        assert f"/markers/{name}".encode() in commands, name
    empty = tmp_path / "empty.html"
    empty.write_text(Meshcat().StaticHtml())
    # rows below Meshcat's "Open Controls" bar
    shot = screenshot(html, tmp_path / "walk.png", tmp_path)[30:]
    blank = screenshot(empty, tmp_path / "empty.png", tmp_path)[30:]
    for rgb in (*LEG_COLOURS, MARKER_COLOURS["planned"]):
        assert _pixels(shot, rgb) > 150, rgb
        assert _pixels(blank, rgb) < 50, rgb
    # the adjusted-foothold spheres are small at this camera distance
    assert _pixels(shot, MARKER_COLOURS["adjusted"]) > 20
    assert _pixels(blank, MARKER_COLOURS["adjusted"]) < 5


def test_walk_scenario_loads_from_yaml(tmp_path):
    """A WalkScenario loads from YAML with Drake's yaml_load_typed; unknown keys and bad
    values raise ConfigError naming them."""
    path = tmp_path / "walk.yaml"
    path.write_text("name: yaml_turn\nfootsteps:\n  kind: curved\n  turn_radius: 2.0\n"
                    "wbc:\n  solver: osqp\n")
    scenario = WALK.load_config(path)
    assert (scenario.name, scenario.footsteps.kind, scenario.footsteps.turn_radius) == (
        "yaml_turn", "curved", 2.0)
    assert scenario.wbc.solver == "osqp"
    path.write_text("name: x\nfootsteps:\n  step_tme: 0.8\n")
    with pytest.raises(ConfigError, match="footsteps.step_tme"):
        WALK.load_config(path)
    path.write_text("footsteps:\n  step_time: -1.0\n")
    with pytest.raises(ConfigError, match="footsteps.step_time=-1.0"):
        WALK.load_config(path)


def test_qp_failures_during_a_walk_are_survived_and_counted(monkeypatch):
    """Every 25th QP solve is made to fail: the controller holds its last torques for that
    tick, the walk goes on without falling, and metrics count each failure."""
    from loco_drake.wbc.qp import WholeBodyQp
    from loco_drake.wbc.solvers import QpResult

    solve = WholeBodyQp.solve
    calls = {"n": 0}

    def flaky(self):
        result = solve(self)
        calls["n"] += 1
        if calls["n"] % 25 == 0:
            return QpResult(result.x, False, "injected failure", result.solve_time_s,
                            result.iterations)
        return result

    monkeypatch.setattr(WholeBodyQp, "solve", flaky)
    metrics = run_experiment(WALK, _walk("flat", {"footsteps.num_steps": 6, "duration": 3.0,
                                                  "pipelined_controller": False}),
                             html=False, progress=False).metrics
    assert metrics["fell"] is False
    assert metrics["qp"]["solves"] == calls["n"]
    assert metrics["qp"]["failures"] == calls["n"] // 25 > 50
    assert metrics["dcm_error_rms_m"] <= 0.03


@pytest.mark.parametrize("yaml_text, match", [
    ("dcm:\n  preview_steps: .nan\n", "dcm.preview_steps=nan"),
    ("dcm:\n  k_xi: fast\n", "dcm.k_xi"),
    ("simulation:\n  plant:\n    discrete_contact_approximation: soft\n",
     "simulation.plant.discrete_contact_approximation='soft'"),
    ("push:\n  direction: z\n", "push.direction='z'"),
    ("duration: -1.0\n", "duration=-1.0"),
])
def test_walk_config_errors_name_the_field(tmp_path, yaml_text, match):
    """NaN integers, strings for gains, unknown contact approximations and push
    directions, negative durations raise ConfigError naming the field."""
    path = tmp_path / "bad.yaml"
    path.write_text(yaml_text)
    with pytest.raises(ConfigError, match=match):
        WALK.load_config(path)


@pytest.mark.parametrize("overrides, match", [
    ({"dcm.k_xi": "3.0"}, "dcm.k_xi='3.0'"),
    ({"dcm.preview_steps": float("nan")}, "dcm.preview_steps=nan"),
    ({"footsteps.num_steps": True}, "footsteps.num_steps=True"),
])
def test_walk_overrides_of_the_wrong_type_are_named(overrides, match):
    """Overrides are type-checked: a string gain, a NaN or a bool integer raise."""
    with pytest.raises(ConfigError, match=match):
        _walk("flat", overrides)


def test_every_walk_preset_loads_with_its_description():
    """The presets load onto the defaults, are named after their files and describe
    themselves; ``push`` pushes the pelvis origin sideways at 3.3 s."""
    assert list(WALK.presets()) == ["flat", "lean", "long-steps", "push", "stairs", "turn",
                                    "turn-in-place", "velocity"]
    for name, description in WALK.descriptions().items():
        assert WALK.make_config(name).name == name and description, name
    push = WALK.make_config("push").push
    assert (push.force, push.direction, push.start, push.duration, push.height) == (
        150.0, "y", 3.3, 0.1, 0.0)


def test_walk_ends_after_the_final_stance_begins():
    """With ``duration`` 0 the run ends 1.5 s after the final stance begins."""
    config = _walk("flat", {"footsteps.num_steps": 6})
    built = WALK.build(config)
    assert WALK.end_time(config, built) == pytest.approx(built.plan.step_start(5) + 1.5)
    assert WALK.end_time(WALK.make_config("flat", duration=2.0), built) == 2.0


def test_push_search_brackets_and_bisects(monkeypatch):
    """The push search doubles ``high`` while survived, then bisects to ``tolerance``; a
    failed ``low`` ends it with nothing survived."""
    config = WALK.make_config("push")
    monkeypatch.setattr(type(WALK), "survives_push",
                        lambda self, config, force, direction=None: force <= 1000.0)
    found = WALK.largest_survived_push(config, "x")
    assert found.parameter == "push_force_n"
    assert found.survived <= 1000.0 < found.failed <= found.survived + 10.0
    assert [t.value for t in found.trials[:3]] == [0.0, 600.0, 1200.0]
    monkeypatch.setattr(type(WALK), "survives_push",
                        lambda self, config, force, direction=None: False)
    found = WALK.largest_survived_push(config, "x")
    assert (found.survived, found.failed, len(found.trials)) == (None, 0.0, 1)
