"""Cases, rows and summary of a Monte-Carlo campaign (``loco-drake campaign random``).

Sample ``i`` of a :class:`~.random_spec.RandomCampaignSpec` is one simulation of the
experiment with the campaign's settings and its own draw of every distribution
(:func:`~.random_spec.draw`). Its ``case_id`` is derived from the context, the campaign's
seed, ``i`` and the drawn values, so a rerun skips it and another campaign never takes it
for its own. Each case is a chain of one for the executor.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

import numpy as np

from loco_drake.campaigns.cases import (
    CampaignContext,
    apply_campaign_settings,
    context_identity,
    simulate_case,
)
from loco_drake.campaigns.random_spec import (
    check_distributed_fields,
    draw,
    flat_parameters,
    has_field,
    parameter_columns,
)
from loco_drake.campaigns.results import OUTCOME_TYPES, outcome

#: Columns every Monte-Carlo row starts with, before the drawn parameters.
CASE_TYPES = {"case_id": str, "experiment": str, "scenario": str, "robot": str,
              "sample": int, "seed": int}
#: Metrics summarised over the completed cases: column → label.
SUMMARISED = {"dcm_error_rms_m": "DCM error RMS [m]", "dcm_error_max_m": "DCM error max [m]",
              "foothold_error_max_m": "foothold error max [m]"}
#: Field of the experiment's config seeded with each sample's seed (when it exists).
NOISE_SEED_FIELD = "errors.state_noise.seed"


@dataclass(frozen=True)
class RandomCase:
    """One sample of a Monte-Carlo campaign.

    Attributes:
        context: experiment, scenario, robot, simulated time and settings of the campaign.
        sample: index ``i`` of the sample.
        values: ``(path, value)`` pairs drawn for it (sorted by path).
        columns: the parameter columns of the campaign's rows.
        case_id: stable id of all the above and the campaign's seed.
        seed: integer < 2**32 from the same digest (seeds the state noise).
    """

    context: CampaignContext
    sample: int
    values: tuple
    columns: tuple
    case_id: str
    seed: int

    def row_of(self, case, metrics: dict, error, wall_time_s: float) -> dict:
        """The row of this case (the executor's error rows use it)."""
        return random_row(case, metrics, error, wall_time_s)


class SingleCase:
    """A chain of one case for :func:`~.execute.execute_chains`."""

    def __init__(self, case: RandomCase) -> None:
        self.case, self.cases, self.finished = case, [], False
        self.key = (case.sample,)

    def next_case(self, survived: bool | None = None):
        """The case first, then None."""
        if self.cases:
            self.finished = True
            return None
        self.cases.append(self.case)
        return self.case

    def expected(self) -> int:
        return 1


def column_types(columns) -> dict:
    """The columns of the campaign's ``results.csv`` and their types."""
    return {**CASE_TYPES, **{column: float for column in columns}, **OUTCOME_TYPES}


def make_random_cases(spec, context: CampaignContext, config) -> list[RandomCase]:
    """The ``spec.samples`` cases of ``spec`` on its base ``config``.

    Raises:
        ConfigError: a distribution on a field that is not a number (or list of them).
    """
    nominal = check_distributed_fields(spec, config)
    columns = tuple(parameter_columns(nominal))
    cases = []
    for index in range(spec.samples):
        values = draw(spec, nominal, index)
        document = json.dumps([*context_identity(context), spec.seed, index,
                               sorted(values.items())])
        digest = hashlib.sha256(document.encode()).hexdigest()
        cases.append(RandomCase(context, index, tuple(sorted(values.items())), columns,
                                f"s{index}-{digest[:10]}", int(digest[10:18], 16)))
    return cases


def case_config(case: RandomCase):
    """The experiment's config of ``case``: the preset, the campaign's settings, robot and
    simulated time, the drawn values and (when the config has it) the state noise seeded
    with the case's seed; validated."""
    from loco_drake.experiments.registry import get_experiment

    context = case.context
    config = get_experiment(context.experiment).make_config(context.scenario)
    config = apply_campaign_settings(config, context.settings_dict())
    config = apply_campaign_settings(config, {"robot": context.robot,
                                              "duration": context.duration})
    values = dict(case.values)
    if has_field(config, NOISE_SEED_FIELD):
        values[NOISE_SEED_FIELD] = case.seed
    return apply_campaign_settings(config, values, "distributions")


def run_random_case(case: RandomCase) -> dict:
    """Simulate ``case`` (on a worker); its row (:func:`random_row`); see
    :func:`~.cases.simulate_case`."""
    return simulate_case(case, case_config, random_row)


def random_row(case: RandomCase, metrics: dict, error, wall_time_s: float) -> dict:
    """The row of ``case`` from its run's ``metrics`` (empty after an ``error``)."""
    context = case.context
    row = {"case_id": case.case_id, "experiment": context.experiment,
           "scenario": context.scenario, "robot": context.robot, "sample": case.sample,
           "seed": case.seed, **flat_parameters(dict(case.values)),
           **outcome(context.experiment, metrics, error, wall_time_s)}
    return {key: row.get(key) for key in column_types(case.columns)}


def distribution_summary(values) -> dict | None:
    """Count, mean, std, 5/50/95th percentiles and max of ``values`` (None: empty)."""
    values = np.asarray([v for v in values if v is not None], dtype=float)
    if values.size == 0:
        return None
    p5, p50, p95 = np.percentile(values, [5.0, 50.0, 95.0])
    return {"count": int(values.size), "mean": float(values.mean()),
            "std": float(values.std()), "p5": float(p5), "median": float(p50),
            "p95": float(p95), "max": float(values.max())}


def random_summary(spec, context, cases, rows: dict, ran: int, wall_time_s: float,
                   workers: int, threads: int) -> dict:
    """The content of a Monte-Carlo campaign's ``summary.json``: counts, the survival rate
    (share of the cases survived, errors counted as not survived) and the distribution of
    every :data:`SUMMARISED` metric over the completed cases."""
    import dataclasses

    from loco_drake.campaigns.summary import counts

    own = [rows[case.case_id] for case in cases if case.case_id in rows]
    completed = [r for r in own if r["completed"]]
    return {"command": "campaign random", "context": dataclasses.asdict(context),
            "spec": dataclasses.asdict(spec), "counts": counts(own, ran),
            "survival_rate": float(np.mean([bool(r["survived"]) for r in own]))
            if own else None,
            "metrics": {key: distribution_summary(r[key] for r in completed)
                        for key in SUMMARISED},
            "parameters": {column: distribution_summary(r[column] for r in own)
                           for column in (cases[0].columns if cases else ())},
            "wall_time_s": float(wall_time_s), "workers": int(workers),
            "threads": int(threads)}
