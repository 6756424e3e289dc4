"""The push campaign's spec, its YAML and command-line forms, case ids and angled pushes."""

import dataclasses

import numpy as np
import pytest

from loco_drake.campaigns.cases import CampaignContext, make_case
from loco_drake.campaigns.spec import BisectionSpec, PushCampaignSpec
from loco_drake.cli import main
from loco_drake.errors import ConfigError
from loco_drake.experiments.config import PushConfig, load_config, load_config_text

CONTEXT = CampaignContext("stand", "still", "loco_humanoid", 0.5)


@pytest.mark.parametrize("fields, named", [
    ({"experiment": "run"}, "experiment='run'"),
    ({"directions": 0}, "directions=0"),
    ({"directions": 4, "angles": [0.0]}, "directions=4 and angles"),
    ({"angles": [0.0, 360.0]}, "angles[1]=360.0 repeats angles[0]"),
    ({"angles": [float("nan")]}, "angles[0]"),
    ({"magnitudes": [10.0, -5.0]}, "magnitudes[1]=-5.0"),
    ({"magnitudes": [10.0], "bisection": BisectionSpec()}, "magnitudes and bisection"),
    ({"bisection": BisectionSpec(low=100.0, high=50.0)}, "bisection.high=50.0"),
    ({"bisection": BisectionSpec(tolerance=0.0)}, "bisection.tolerance=0.0"),
    ({"bisection": BisectionSpec(high=400.0, max_value=100.0)}, "bisection.max_value=100.0"),
    ({"experiment": "walk", "phases": [1.0]}, "phases[0]=1.0"),
    ({"phases": [-0.1]}, "phases[0]=-0.1"),
    ({"phases": []}, "phases=[]"),
    ({"durations": [0.0]}, "durations[0]=0.0"),
    ({"duration": 1e5}, "duration=100000.0"),
    ({"max_retries": -1}, "max_retries=-1"),
    ({"scenario": " "}, "scenario=' '"),
])
def test_invalid_spec_values_are_named(fields, named):
    """Every invalid field of the spec raises ConfigError naming the field and value."""
    with pytest.raises(ConfigError, match=named.replace("[", r"\[").replace("]", r"\]")):
        PushCampaignSpec(**fields)


def test_spec_defaults_and_directions():
    """The defaults are a valid bisection campaign of 8 directions from +x; ``directions``
    N spreads N angles evenly from 0 deg, ``angles`` lists them."""
    spec = PushCampaignSpec()
    assert spec.mode == "bisection" and spec.search == BisectionSpec()
    assert spec.angle_list() == [45.0 * i for i in range(8)]
    assert PushCampaignSpec(directions=3).angle_list() == [0.0, 120.0, 240.0]
    grid = PushCampaignSpec(angles=[10.0, -90.0], magnitudes=[50.0])
    assert grid.mode == "grid" and grid.angle_list() == [10.0, -90.0]


def test_spec_loads_from_yaml_and_errors_name_file_and_field(tmp_path):
    """A YAML spec loads onto the defaults (nested bisection included); an invalid value
    in a file is a ConfigError naming the file, the field and the value."""
    path = tmp_path / "campaign.yaml"
    path.write_text("experiment: stand\nangles: [0, 90]\nbisection: {low: 0, high: 200, "
                    "tolerance: 25}\nphases: [0.2]\nduration: 0.6\n")
    spec = load_config(PushCampaignSpec, path)
    assert spec.angles == [0.0, 90.0] and spec.bisection == BisectionSpec(0.0, 200.0, 25.0)
    assert spec.phases == [0.2] and spec.duration == 0.6
    with pytest.raises(ConfigError, match=r"campaign.yaml.*magnitudes\[0\]=-1.0"):
        path.write_text("magnitudes: [-1]\n")
        load_config(PushCampaignSpec, path)
    with pytest.raises(ConfigError, match="directions"):
        load_config_text(PushCampaignSpec, "directions: many\n")


@pytest.mark.parametrize("argv, named", [
    (["--experiment", "stand", "--magnitudes", "10,abc"], "--magnitudes='10,abc': 'abc'"),
    (["--experiment", "stand", "--bisect", "0:100"], "--bisect='0:100' must be"),
    (["--experiment", "hop", "--magnitudes", "10"], "experiment='hop'"),
    (["--experiment", "stand", "--magnitudes", "10", "--phases", "0.2,x"], "--phases="),
    (["--magnitudes", "10"], "--experiment (stand or walk) or --spec"),
    (["--experiment", "stand", "--directions", "3", "--angles", "0"], "not allowed with"),
    (["--experiment", "stand", "--workers", "2", "--scheduler", "tcp://x:1"],
     "not allowed with"),
    (["--experiment", "stand", "--magnitudes", "10", "--workers", "0"], "--workers=0"),
    (["--experiment", "stand", "--magnitudes", "10", "--phases", "20"], "phases[0]=20.0"),
    (["--experiment", "stand", "--magnitudes", "10", "--scenario", "nope"], "scenario="),
    (["--experiment", "stand", "--magnitudes", "10", "--robot", "nobody"], "robot='nobody'"),
    (["--spec", "missing.yaml"], "missing.yaml"),
])
def test_bad_options_are_one_line_and_exit_2(argv, named, tmp_path, capsys):
    """A bad option or spec is one line ``loco-drake: error: ...`` naming it, exit 2,
    before anything is simulated (``--out`` stays absent)."""
    out = tmp_path / "campaign"
    code = _exit_code(["campaign", "push", *argv, "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and err[0].startswith("loco-drake: error:"), err
    assert named in err[0]
    assert not out.exists()


def _exit_code(argv) -> int:
    """The exit code of ``main(argv)`` (argparse's errors exit from inside it)."""
    try:
        return main(argv)
    except SystemExit as exit_info:
        return exit_info.code


def test_missing_out_is_an_argparse_error(capsys):
    """``--out`` is required: one line, exit 2."""
    assert _exit_code(["campaign", "push", "--experiment", "stand"]) == 2
    assert capsys.readouterr().err.strip().startswith("loco-drake: error:")


def test_case_ids_are_stable_and_distinguish_every_parameter():
    """The id of a case is a function of its parameters only (same parameters, same id
    and seed, readable prefix); any other direction, force, phase, push duration or
    context gives another id."""
    case = make_case(CONTEXT, 90.0, 150.0, 0.2, 0.2, 0.1)
    again = make_case(CONTEXT, 90.0, 150.0, 0.2, 0.2, 0.1)
    assert case.case_id == again.case_id and case.seed == again.seed
    assert case.case_id.startswith("a90-f150-p0.2-d0.1-")
    assert case.case_id == "a90-f150-p0.2-d0.1-" + case.case_id.split("-")[-1]
    others = [make_case(CONTEXT, 91.0, 150.0, 0.2, 0.2, 0.1),
              make_case(CONTEXT, 90.0, 150.5, 0.2, 0.2, 0.1),
              make_case(CONTEXT, 90.0, 150.0, 0.3, 0.3, 0.1),
              make_case(CONTEXT, 90.0, 150.0, 0.2, 0.2, 0.2),
              make_case(dataclasses.replace(CONTEXT, duration=0.6), 90.0, 150.0, 0.2, 0.2, 0.1),
              make_case(dataclasses.replace(CONTEXT, scenario="push"), 90.0, 150.0, 0.2, 0.2,
                        0.1)]
    assert len({case.case_id} | {other.case_id for other in others}) == 1 + len(others)


def test_push_vector_of_an_angle():
    """``PushConfig.angle`` [deg] from +x towards +y replaces ``direction``: 90 deg is +y,
    180 deg is -x, 45 deg splits the force; a non-finite angle is a named ConfigError."""
    assert np.allclose(PushConfig(force=100.0, direction="x", angle=90.0).vector,
                       [0.0, 100.0, 0.0])
    assert np.allclose(PushConfig(force=100.0, angle=180.0).vector, [-100.0, 0.0, 0.0])
    assert np.allclose(PushConfig(force=100.0, angle=45.0).vector,
                       [100.0 / np.sqrt(2), 100.0 / np.sqrt(2), 0.0])
    assert np.allclose(PushConfig(force=100.0, direction="-y").vector, [0.0, -100.0, 0.0])
    with pytest.raises(ConfigError, match="push.angle=inf"):
        PushConfig(force=1.0, angle=float("inf")).validate()


def test_options_replace_the_fields_of_a_spec_file(tmp_path):
    """``--spec FILE`` gives the fields, each option replaces its own: ``--magnitudes``
    turns the file's bisection into a grid, ``--angles`` replaces ``directions``, the
    other fields stay as in the file."""
    from loco_drake.campaigns.command import campaign_spec
    from loco_drake.cli import build_parser

    path = tmp_path / "campaign.yaml"
    path.write_text("experiment: stand\ndirections: 6\nbisection: {high: 300}\n"
                    "durations: [0.05, 0.1]\nmax_retries: 3\n")
    args = build_parser().parse_args(["campaign", "push", "--spec", str(path),
                                      "--magnitudes", "50,100", "--angles", "0,45",
                                      "--phases", "0.2", "--out", str(tmp_path / "out")])
    spec = campaign_spec(args)
    assert spec.mode == "grid" and spec.magnitudes == [50.0, 100.0] and spec.bisection is None
    assert spec.angle_list() == [0.0, 45.0] and spec.directions is None
    assert spec.durations == [0.05, 0.1] and spec.max_retries == 3 and spec.phases == [0.2]
    args = build_parser().parse_args(["campaign", "push", "--spec", str(path), "--bisect",
                                      "10:200:5:800", "--out", str(tmp_path / "out")])
    assert campaign_spec(args).bisection == BisectionSpec(10.0, 200.0, 5.0, 800.0)


def test_settings_reach_every_case_and_its_id(tmp_path):
    """``--set`` and ``settings:`` set dotted fields of the experiment's config in every
    case (YAML values: false, integers); they are part of the case ids, so a twin campaign
    never resumes the other's cases; the push, robot and duration stay the campaign's."""
    from loco_drake.campaigns.cases import base_config, campaign_context, case_config
    from loco_drake.campaigns.command import campaign_spec
    from loco_drake.cli import build_parser

    args = build_parser().parse_args(
        ["campaign", "push", "--experiment", "walk", "--set", "dcm.step_adjustment=false",
         "--set", "footsteps.num_steps=6", "--phases", "0.4", "--out", str(tmp_path)])
    spec = campaign_spec(args)
    assert spec.settings == {"dcm.step_adjustment": False, "footsteps.num_steps": 6}
    config = base_config(spec)
    context = campaign_context(spec, config)
    case = make_case(context, 90.0, 100.0, 0.4, 3.0, 0.1)
    twin = make_case(campaign_context(dataclasses.replace(spec, settings={}), config),
                     90.0, 100.0, 0.4, 3.0, 0.1)
    assert case.case_id != twin.case_id
    simulated = case_config(case)
    assert simulated.dcm.step_adjustment is False and simulated.footsteps.num_steps == 6
    assert simulated.push.force == 100.0 and simulated.push.angle == 90.0
    path = tmp_path / "twin.yaml"
    path.write_text("experiment: walk\nsettings:\n  dcm.step_adjustment: false\n")
    from loco_drake.campaigns.spec import load_spec
    assert load_spec(PushCampaignSpec, path).settings == {"dcm.step_adjustment": False}


@pytest.mark.parametrize("settings, named", [
    ({"push.force": 10.0}, "settings.push.force: 'push' is set by the campaign"),
    ({"duration": 1.0}, "settings.duration"),
    ({"dcm..k_xi": 1.0}, "dotted field path"),
    ({"dcm.k_xi": {"a": 1}}, "scalar or a list"),
    ({"dcm.k_xi": float("nan")}, "must be finite"),
])
def test_invalid_settings_are_named(settings, named):
    """Settings that are not dotted paths, hold a mapping or NaN, or set what the campaign
    sets itself are ConfigErrors naming them."""
    with pytest.raises(ConfigError, match=named):
        PushCampaignSpec(settings=settings)


def test_settings_naming_no_field_are_named_before_anything_runs():
    """A setting on no field of the experiment's config is named by base_config."""
    from loco_drake.campaigns.cases import base_config

    with pytest.raises(ConfigError, match="settings: 'dcm.nope' names no field"):
        base_config(PushCampaignSpec(experiment="walk", settings={"dcm.nope": 1.0}))
