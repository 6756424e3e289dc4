"""``loco-drake campaign tune``: an Optuna study whose trials run as campaigns on Dask,
resumed from its journal file."""

import json

import pytest
from campaign_helpers import gain_rule_function, rule_function

from loco_drake.campaigns.random_spec import Distribution
from loco_drake.campaigns.tune import (
    ParameterRange,
    TuneCampaignSpec,
    TunePushSpec,
    run_tune_campaign,
)
from loco_drake.cli import main
from loco_drake.errors import ConfigError

PNG = b"\x89PNG\r\n\x1a\n"
MASS = {"errors.mass_scale": Distribution(low=0.9, high=1.1)}


def _spec(**fields):
    defaults = {"experiment": "walk", "scenario": "flat", "trials": 14, "seed": 1,
                "samples": 3, "parameters": {"dcm.k_xi": ParameterRange(1.0, 6.0)},
                "distributions": MASS, "settings": {"footsteps.num_steps": 4}}
    return TuneCampaignSpec(**{**defaults, **fields})


def test_the_study_finds_the_best_gain_and_resumes(tmp_path):
    """With a DCM error smallest at k_xi = 3.7, 14 TPE trials on a LocalCluster find a
    best k_xi within 0.6 of it; every trial's 3 cases are rows of results.csv; a rerun
    with 18 trials keeps the 14 and adds 4; summary.json and the history plot are
    written."""
    out = tmp_path / "tune"
    result = run_tune_campaign(_spec(), out, workers=2, progress=False,
                               function=gain_rule_function(3.7))
    best = result.summary["best"]
    assert len(result.summary["trials"]) == 14
    assert abs(best["parameters"]["dcm.k_xi"] - 3.7) < 0.6
    values = [t["value"] for t in result.summary["trials"]]
    assert best["value"] == min(values)
    rows = (out / "results.csv").read_text().splitlines()
    assert len(rows) == 1 + 14 * 3
    again = run_tune_campaign(_spec(trials=18), out, workers=1, progress=False,
                              function=gain_rule_function(3.7))
    numbers = [t["trial"] for t in again.summary["trials"]]
    assert len(numbers) == 18 and numbers[:14] == list(range(14))
    assert again.summary["best"]["value"] <= best["value"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["objective"] == "dcm_error" and summary["direction"] == "minimize"
    assert (out / "tune_history.png").read_bytes()[:8] == PNG


def test_the_smallest_push_objective_is_the_weakest_direction(tmp_path):
    """smallest_push: each trial bisects every direction; its value is the smallest
    survived push, here the rule's weakest direction within the bisection tolerance."""
    limits = {0.0: 300.0, 90.0: 120.0, 180.0: 250.0, 270.0: 200.0}
    spec = _spec(objective="smallest_push", trials=2, distributions={},
                 push=TunePushSpec(directions=4, phase=0.4, tolerance=10.0, high=400.0))
    result = run_tune_campaign(spec, tmp_path / "push", workers=1, progress=False,
                               function=rule_function(limits))
    for trial in result.summary["trials"]:
        assert 110.0 <= trial["value"] <= 120.0
    assert result.summary["direction"] == "maximize"


@pytest.mark.parametrize("fields, named", [
    ({"objective": "speed"}, "objective='speed'"),
    ({"trials": 0}, "trials=0"),
    ({"parameters": {"dcm.k_xi": ParameterRange(5.0, 1.0)}}, "parameters.dcm.k_xi.low=5.0"),
    ({"parameters": {"dcm.k_xi": ParameterRange(0.0, 1.0, log=True)}}, "log scale"),
    ({"parameters": {"push.force": ParameterRange()}}, "parameters.push.force"),
    ({"settings": {"dcm.k_xi": 3.0}}, "parameters.dcm.k_xi is also set"),
    ({"fall_penalty": 0.0}, "fall_penalty=0.0"),
    ({"objective": "smallest_push", "push": TunePushSpec(phase=1.5)}, "push: phases"),
])
def test_invalid_studies_are_named(fields, named):
    """Every invalid field of a study's spec is a ConfigError naming it."""
    with pytest.raises(ConfigError, match=named):
        _spec(**fields)


def test_a_tuned_field_that_does_not_exist_is_one_line_and_exit_2(tmp_path, capsys):
    """A parameter naming no field of the config is one line and exit 2, before any
    trial (no study file)."""
    path = tmp_path / "tune.yaml"
    path.write_text("parameters:\n  dcm.k_psi: {low: 1, high: 2}\ndistributions:\n"
                    "  errors.mass_scale: {kind: uniform, low: 0.9, high: 1.1}\n")
    code = main(["campaign", "tune", "--spec", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "'dcm.k_psi' names no field" in err
    assert not (tmp_path / "out" / "study.log").exists()


@pytest.mark.slow
def test_a_real_study_of_two_trials(tmp_path):
    """Two trials of one simulated 4-step walk each: both complete with a DCM error of a
    walk that survived (well under the 1 m fall penalty), the gains of the two differ."""
    spec = _spec(trials=2, samples=1)
    result = run_tune_campaign(spec, tmp_path / "tune", workers=1, progress=False)
    trials = result.summary["trials"]
    assert len(trials) == 2
    assert all(0.0 < t["value"] < 0.05 for t in trials)
    assert trials[0]["parameters"] != trials[1]["parameters"]
