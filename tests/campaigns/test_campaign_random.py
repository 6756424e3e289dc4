"""Monte-Carlo campaigns (``loco-drake campaign random``): the spec and its YAML, the draws,
a campaign on a local cluster with resume and a raising case, and bad specs."""

import csv
import json

import numpy as np
import pytest
from campaign_helpers import mass_rule_function

from loco_drake.campaigns.campaign import run_random_campaign
from loco_drake.campaigns.cases import base_config, campaign_context
from loco_drake.campaigns.monte_carlo import case_config, make_random_cases
from loco_drake.campaigns.random_spec import Distribution, RandomCampaignSpec
from loco_drake.campaigns.spec import load_spec
from loco_drake.cli import main
from loco_drake.errors import ConfigError

PNG = b"\x89PNG\r\n\x1a\n"
SPEC_TEXT = """\
experiment: walk
scenario: flat
samples: 12
seed: 5
settings: {footsteps.num_steps: 4}
distributions:
  errors.mass_scale: {kind: uniform, low: 0.9, high: 1.1}
  errors.torso_com_offset: {kind: normal, mean: 0.0, std: 0.01}
  errors.controller_delay_steps: {kind: choice, values: [0, 1, 2]}
"""


def _spec(tmp_path, text=SPEC_TEXT):
    path = tmp_path / "spec.yaml"
    path.write_text(text)
    return load_spec(RandomCampaignSpec, path)


def _cases(spec):
    config = base_config(spec)
    return make_random_cases(spec, campaign_context(spec, config), config)


def test_draws_are_seeded_bounded_typed_and_reach_the_config(tmp_path):
    """Each sample draws from default_rng([seed, i]): the same spec gives the same cases,
    another seed other ones; uniform draws lie in their bounds, a list field gets one draw
    per entry, an integer field integers of its choice; the case's config holds the draws,
    the settings and the state-noise seed of the case."""
    spec = _spec(tmp_path)
    cases = _cases(spec)
    assert len(cases) == 12 and len({c.case_id for c in cases}) == 12
    assert [c.case_id for c in _cases(spec)] == [c.case_id for c in cases]
    other = _cases(RandomCampaignSpec(**{**spec.__dict__, "seed": 6}))
    assert not {c.case_id for c in other} & {c.case_id for c in cases}
    values = [dict(c.values) for c in cases]
    scales = np.array([v["errors.mass_scale"] for v in values])
    assert np.all((scales >= 0.9) & (scales <= 1.1)) and scales.std() > 0.02
    assert all(len(v["errors.torso_com_offset"]) == 3 for v in values)
    delays = {v["errors.controller_delay_steps"] for v in values}
    assert delays <= {0, 1, 2} and len(delays) > 1
    assert all(isinstance(v["errors.controller_delay_steps"], int) for v in values)
    config = case_config(cases[3])
    assert config.footsteps.num_steps == 4
    assert config.errors.mass_scale == values[3]["errors.mass_scale"]
    assert config.errors.torso_com_offset == values[3]["errors.torso_com_offset"]
    assert config.errors.state_noise.seed == cases[3].seed
    assert cases[0].columns == ("errors.controller_delay_steps", "errors.mass_scale",
                                "errors.torso_com_offset[0]", "errors.torso_com_offset[1]",
                                "errors.torso_com_offset[2]")


@pytest.mark.parametrize("fields, named", [
    ({"experiment": "run"}, "experiment='run'"),
    ({"samples": 0}, "samples=0"),
    ({"seed": -1}, "seed=-1"),
    ({"duration": -1.0}, "duration=-1.0"),
    ({"distributions": {"errors.mass_scale": Distribution(low=2.0, high=1.0)}},
     "distributions.errors.mass_scale.low=2.0"),
    ({"distributions": {"errors.mass_scale": Distribution(kind="normal", std=-1.0)}},
     "distributions.errors.mass_scale.std=-1.0"),
    ({"distributions": {"errors.mass_scale": Distribution(kind="choice")}},
     r"distributions.errors.mass_scale.values=\[\]"),
    ({"distributions": {"errors.mass_scale": Distribution(kind="beta")}},
     "distributions.errors.mass_scale.kind='beta'"),
    ({"distributions": {"duration": Distribution()}}, "distributions.duration"),
    ({"distributions": {"errors.mass_scale": Distribution(low=1.0, high=1.0)},
      "settings": {"errors.mass_scale": 1.2}}, "settings.errors.mass_scale is also"),
])
def test_invalid_specs_are_named(fields, named):
    """Every invalid field of the spec raises ConfigError naming it."""
    with pytest.raises(ConfigError, match=named):
        RandomCampaignSpec(**fields)


@pytest.mark.parametrize("distributions, named", [
    ({}, "distributions={}"),
    ({"errors.nope": Distribution()}, "distributions.errors.nope: 'nope' names no field"),
    ({"robot_x": Distribution()}, "'robot_x' names no field"),
    ({"footsteps.kind": Distribution()}, "not a number"),
    ({"errors.controller_delay_steps": Distribution(low=0.0, high=2.0)}, "integer"),
])
def test_distributions_on_fields_that_cannot_take_them_are_named(distributions, named):
    """A distribution on no field, on a non-number or non-integrally on an integer is a
    ConfigError before anything runs."""
    spec = RandomCampaignSpec(distributions=distributions)
    with pytest.raises(ConfigError, match=named):
        _cases(spec)


def test_a_local_campaign_writes_rows_summary_plots_and_resumes(tmp_path):
    """On a LocalCluster of 2 workers: one row per sample with its drawn parameters in
    their own columns, the raising sample recorded with its error, the survival rate and
    error distributions in summary.json, two PNGs; a rerun resumes every finished sample
    and runs the errored one again."""
    spec = _spec(tmp_path)
    out = tmp_path / "mc"
    result = run_random_campaign(spec, out, workers=2, progress=False,
                                 function=mass_rule_function(1.0, raise_sample=4))
    with open(out / "results.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 12 and "errors.torso_com_offset[2]" in rows[0]
    errored = [r for r in rows if r["error"]]
    assert len(errored) == 1 and "no sample 4" in errored[0]["error"]
    for row in rows:
        if not row["error"]:
            assert row["survived"] == ("true" if float(row["errors.mass_scale"]) <= 1.0
                                       else "false")
    summary = json.loads((out / "summary.json").read_text())
    survived = sum(r["survived"] == "true" for r in rows)
    assert summary["counts"]["cases"] == 12 and summary["counts"]["errors"] == 1
    assert summary["survival_rate"] == pytest.approx(survived / 12)
    rms = [abs(float(r["errors.mass_scale"]) - 1.0) for r in rows if not r["error"]]
    assert summary["metrics"]["dcm_error_rms_m"]["median"] == pytest.approx(np.median(rms))
    assert summary["metrics"]["dcm_error_rms_m"]["count"] == 11
    for name in result.summary["artifacts"]["plots"]:
        assert (out / name).read_bytes()[:8] == PNG
    again = run_random_campaign(spec, out, workers=1, progress=False,
                                function=mass_rule_function(1.0))
    assert again.summary["counts"]["ran"] == 1 and again.summary["counts"]["resumed"] == 11
    assert again.summary["counts"]["errors"] == 0


def test_bad_specs_and_options_are_one_line_and_exit_2(tmp_path, capsys):
    """A missing spec file, a bad distribution in it, an unknown field, a bad --set and
    --workers 0 are one line on stderr and exit code 2, before any simulation."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("distributions:\n  errors.mass_scale: {kind: uniform, low: 3, high: 1}\n")
    unknown = tmp_path / "unknown.yaml"
    unknown.write_text("distributions:\n  errors.massscale: {kind: uniform}\n")
    good = tmp_path / "good.yaml"
    good.write_text(SPEC_TEXT)
    for argv, named in [
            (["--spec", str(tmp_path / "none.yaml")], "none.yaml"),
            (["--spec", str(bad)], "distributions.errors.mass_scale.low=3.0"),
            (["--spec", str(unknown)], "'massscale' names no field"),
            (["--spec", str(good), "--set", "footsteps.num_steps"], "FIELD=VALUE"),
            (["--spec", str(good), "--workers", "0"], "--workers=0")]:
        code = main(["campaign", "random", *argv, "--out", str(tmp_path / "out")])
        err = capsys.readouterr().err.strip()
        assert code == 2 and len(err.splitlines()) == 1, err
        assert named in err and err.startswith("loco-drake: error:")
    assert not (tmp_path / "out" / "results.csv").exists()


@pytest.mark.slow
def test_a_real_campaign_of_two_short_walks(tmp_path, capsys):
    """``campaign random`` simulates: two 4-step walks with ±10 % mass errors on one
    worker both survive, with DCM errors below 5 cm."""
    path = tmp_path / "spec.yaml"
    path.write_text(SPEC_TEXT.replace("samples: 12", "samples: 2"))
    out = tmp_path / "mc"
    code = main(["campaign", "random", "--spec", str(path), "--workers", "1",
                 "--out", str(out)])
    stdout = capsys.readouterr().out
    assert code == 0, stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["counts"]["survived"] == 2 and summary["survival_rate"] == 1.0
    assert summary["metrics"]["dcm_error_rms_m"]["max"] < 0.05
    assert "2 survived (100.0 %)" in stdout


def test_the_shipped_specs_load_and_plan():
    """Every spec in loco_drake/campaigns/specs loads and resolves to its cases (the
    Monte-Carlo ones to 100 samples, the optional friction drawn like a number; a study
    to the cases of one trial)."""
    from importlib.resources import files

    from loco_drake.campaigns.campaign import plan_campaign
    from loco_drake.campaigns.spec import PushCampaignSpec

    specs = sorted(p for p in files("loco_drake.campaigns").joinpath("specs").iterdir()
                   if p.name.endswith(".yaml"))
    assert len(specs) >= 3
    from loco_drake.campaigns.tune import TuneCampaignSpec, _trial_chains

    for path in specs:
        if "tune" in path.name:
            spec = load_spec(TuneCampaignSpec, path)
            chains, _, _ = _trial_chains(spec, {p: r.low for p, r in spec.parameters.items()})
            assert len(chains) == spec.samples
        elif "push" in path.name:
            plan = plan_campaign(load_spec(PushCampaignSpec, path))
            assert len(plan.chains) == 24
        else:
            spec = load_spec(RandomCampaignSpec, path)
            cases = _cases(spec)
            assert len(cases) == spec.samples == 100
            assert all(case_config(c).errors is not None for c in cases[:3])
