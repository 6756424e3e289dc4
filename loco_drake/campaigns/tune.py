"""``loco-drake campaign tune``: an Optuna study over config fields whose trials run as
campaigns on the same Dask executor.

A trial sets the tuned fields (``parameters``, dotted paths of the experiment's config,
e.g. ``dcm.k_xi``) to Optuna's suggestions and evaluates the ``objective``:

- ``"dcm_error"`` (minimised): the mean over ``samples`` walks of ``dcm_error_rms_m`` [m],
  each with its draw of the model errors of ``distributions`` (the same draws in every
  trial: sample ``i`` always draws from ``default_rng([seed, i])``), a case not survived
  counting as ``fall_penalty`` [m];
- ``"smallest_push"`` (maximised): the smallest, over ``push.directions`` directions, of
  the strongest survived push [N] (a bisection per direction, onset ``push.phase``,
  length ``push.duration``).

The cases of a trial run in parallel on the cluster and are appended to ``results.csv``
as they finish (with the trial's fields in the case ids: a trial repeated with the same
values resumes its cases); the study itself is an Optuna journal file ``study.log`` in
``--out``, so a rerun resumes it until ``trials`` trials are complete (a trial cut off
mid-way is marked failed and not counted). ``summary.json`` holds the best trial and every
trial's values; ``tune_history.png`` the objective per trial.

No ``from __future__ import annotations``: ``yaml_load_typed`` reads the field types.
"""

import dataclasses
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from loco_drake.campaigns.random_spec import Distribution
from loco_drake.errors import ConfigError
from loco_drake.experiments.config import check_finite_number, check_types
from loco_drake.tools.validation import check_choice, check_positive

#: Objectives of a study and their directions.
OBJECTIVES = {"dcm_error": "minimize", "smallest_push": "maximize"}
#: Name of the study's journal file in ``--out``.
STUDY_FILE = "study.log"
#: Name of the study inside its journal.
STUDY_NAME = "loco-drake-tune"


@dataclass
class ParameterRange:
    """The search range of one tuned field.

    Attributes:
        low, high: bounds (low < high).
        log: sample on a log scale (low > 0).
    """

    low: float = 0.0
    high: float = 1.0
    log: bool = False

    def validate(self, name: str) -> None:
        """Raise :class:`ConfigError` naming ``name`` and the first invalid field."""
        check_types(self, f"{name}.")
        check_finite_number(f"{name}.low", self.low)
        check_finite_number(f"{name}.high", self.high)
        if not self.low < self.high:
            raise ConfigError(f"{name}.low={self.low!r} must be < {name}.high={self.high!r}")
        if self.log and not self.low > 0.0:
            raise ConfigError(f"{name}.low={self.low!r} must be > 0 on a log scale")


@dataclass
class TunePushSpec:
    """The pushes of the ``"smallest_push"`` objective.

    Attributes:
        directions: N directions evenly around the robot from +x.
        phase: onset, a fraction in [0, 1) of the mid-walk step.
        duration: [s] push length.
        low, high, tolerance, max_value: [N] the bisection per direction (see
            :class:`~.spec.BisectionSpec`).
    """

    directions: int = 8
    phase: float = 0.4
    duration: float = 0.1
    low: float = 0.0
    high: float = 400.0
    tolerance: float = 25.0
    max_value: float = 3200.0


@dataclass
class TuneCampaignSpec:
    """An Optuna study over config fields of an experiment.

    Attributes:
        experiment: ``"walk"``.
        scenario: the experiment's preset (None: its default).
        robot: bundled robot name or robot YAML path (None: the preset's).
        duration: [s] simulated time of each case (None: the preset's).
        objective: ``"dcm_error"`` or ``"smallest_push"`` (see the module).
        parameters: dotted field path → its :class:`ParameterRange` (at least one).
        trials: complete trials the study should have.
        seed: seed of Optuna's TPE sampler and of the model-error draws.
        samples: walks per trial of ``"dcm_error"``.
        distributions: model errors of ``"dcm_error"`` (as in ``campaign random``).
        fall_penalty: [m] DCM error counted for a walk not survived.
        push: the pushes of ``"smallest_push"``.
        max_retries: times a case is resubmitted after its worker died or it raised.
        settings: dotted fields set in every case (not tuned ones).
    """

    experiment: str = "walk"
    scenario: str | None = None
    robot: str | None = None
    duration: float | None = None
    objective: str = "dcm_error"
    parameters: dict[str, ParameterRange] = field(default_factory=dict)
    trials: int = 20
    seed: int = 0
    samples: int = 4
    distributions: dict[str, Distribution] = field(default_factory=dict)
    fall_penalty: float = 1.0
    push: TunePushSpec = field(default_factory=TunePushSpec)
    max_retries: int = 1
    settings: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        from loco_drake.campaigns.random_spec import RandomCampaignSpec
        from loco_drake.campaigns.spec import check_campaign_fields, check_settings

        check_campaign_fields(self, ("walk",))
        check_choice("objective", self.objective, tuple(OBJECTIVES))
        if not 1 <= self.trials <= 10_000:
            raise ConfigError(f"trials={self.trials!r} must be an integer in [1, 10000]")
        if self.seed < 0:
            raise ConfigError(f"seed={self.seed!r} must be an integer >= 0")
        check_positive("fall_penalty", self.fall_penalty)
        check_settings(dict.fromkeys(self.parameters, 0.0), ("robot", "duration", "push"),
                       "parameters")
        for path, bounds in self.parameters.items():
            if not isinstance(bounds, ParameterRange):
                raise ConfigError(f"parameters.{path}={bounds!r} must be a range "
                                  "(low, high, log)")
            bounds.validate(f"parameters.{path}")
        for path in sorted(set(self.settings) | set(self.distributions)):
            if path in self.parameters:
                raise ConfigError(f"parameters.{path} is also set by settings or "
                                  "distributions; tune it or set it")
        if self.objective == "dcm_error":
            RandomCampaignSpec(experiment=self.experiment, samples=self.samples,
                               seed=self.seed, distributions=self.distributions,
                               settings=self.settings)
        else:
            self.push_spec({})

    def push_spec(self, settings: dict):
        """The :class:`~.spec.PushCampaignSpec` of one ``"smallest_push"`` trial."""
        from loco_drake.campaigns.spec import BisectionSpec, PushCampaignSpec

        push = self.push
        try:
            return PushCampaignSpec(
                experiment=self.experiment, scenario=self.scenario, robot=self.robot,
                directions=push.directions, phases=[push.phase], durations=[push.duration],
                bisection=BisectionSpec(push.low, push.high, push.tolerance, push.max_value),
                duration=self.duration, max_retries=self.max_retries,
                settings={**self.settings, **settings})
        except ConfigError as exc:
            raise ConfigError(f"push: {exc}") from exc

    def random_spec(self, settings: dict):
        """The :class:`~.random_spec.RandomCampaignSpec` of one ``"dcm_error"`` trial."""
        from loco_drake.campaigns.random_spec import RandomCampaignSpec

        return RandomCampaignSpec(
            experiment=self.experiment, scenario=self.scenario, robot=self.robot,
            duration=self.duration, samples=self.samples, seed=self.seed,
            distributions=self.distributions, max_retries=self.max_retries,
            settings={**self.settings, **settings})


@dataclass
class TuneResult:
    """What :func:`run_tune_campaign` produced: the ``summary`` (also ``summary.json``),
    the plot files and ``out``."""

    summary: dict
    plots: list
    out: Path


def trial_objective(spec: TuneCampaignSpec, rows: list[dict], chains) -> float:
    """The objective of a trial from its rows (``dcm_error``) or chains
    (``smallest_push``)."""
    if spec.objective == "dcm_error":
        errors = [r["dcm_error_rms_m"] if r["survived"] and r["dcm_error_rms_m"] is not None
                  else spec.fall_penalty for r in rows]
        return float(np.mean(errors))
    return float(min((chain.result.survived or 0.0) if chain.result is not None else 0.0
                     for chain in chains))


def _trial_chains(spec: TuneCampaignSpec, settings: dict):
    """``(chains, column types, function)`` of a trial with the tuned ``settings``."""
    from loco_drake.campaigns.campaign import plan_campaign
    from loco_drake.campaigns.cases import base_config, campaign_context, run_case
    from loco_drake.campaigns.monte_carlo import (
        SingleCase,
        column_types,
        make_random_cases,
        run_random_case,
    )
    from loco_drake.campaigns.results import COLUMN_TYPES

    if spec.objective == "smallest_push":
        return plan_campaign(spec.push_spec(settings)).chains, COLUMN_TYPES, run_case
    trial = spec.random_spec(settings)
    config = base_config(trial)
    cases = make_random_cases(trial, campaign_context(trial, config), config)
    return [SingleCase(c) for c in cases], column_types(cases[0].columns), run_random_case


def run_tune_campaign(spec: TuneCampaignSpec, out, *, workers: int | None = None,
                      scheduler: str | None = None, progress: bool = True,
                      function=None, stream=None) -> TuneResult:
    """Run (or resume) the study ``spec`` into ``out``: trials until ``spec.trials`` are
    complete, each trial's cases on the campaign's Dask client.

    Args:
        function: the case function (default: the objective's own,
            :func:`~.cases.run_case` or :func:`~.monte_carlo.run_random_case`).

    Raises:
        ConfigError: invalid spec, field, ``out`` or scheduler (before any trial runs).
    """
    try:
        import optuna
    except ImportError:
        raise ConfigError("campaign tune needs Optuna: pip install 'loco-drake[tune]'") \
            from None

    from loco_drake.campaigns.execute import (
        campaign_client,
        check_cluster_options,
        execute_chains,
    )
    from loco_drake.campaigns.progress import CampaignProgress
    from loco_drake.campaigns.results import ResultsStore
    from loco_drake.campaigns.summary import write_summary
    from loco_drake.experiments.output import check_output_dir

    out = check_output_dir(out)
    spec.validate()
    if not spec.parameters:
        raise ConfigError("parameters={} must name at least one field to tune")
    check_cluster_options(workers, scheduler)
    midpoint = {path: _midpoint(bounds) for path, bounds in spec.parameters.items()}
    chains, types, default_function = _trial_chains(spec, midpoint)  # checks the fields
    function = default_function if function is None else function
    out.mkdir(parents=True, exist_ok=True)
    study = _study(spec, out)
    store = ResultsStore(out / "results.csv", types)
    start = time.perf_counter()
    with campaign_client(workers, scheduler) as client:
        bar = CampaignProgress(spec.trials, "campaign tune", stream) if progress else None
        try:
            while _complete(study) < spec.trials:
                trial = study.ask()
                settings = {path: trial.suggest_float(path, b.low, b.high, log=b.log)
                            for path, b in sorted(spec.parameters.items())}
                try:
                    chains, _, _ = _trial_chains(spec, settings)
                    execute_chains(client, chains, store, function=function,
                                   retries=spec.max_retries)
                except BaseException:
                    study.tell(trial, state=optuna.trial.TrialState.FAIL)
                    raise
                rows = [store[c.case_id] for chain in chains for c in chain.cases]
                study.tell(trial, trial_objective(spec, rows, chains))
                if bar is not None:
                    bar.update(done=_complete(study), fell=0, failed=0, resumed=0,
                               running=0, total=spec.trials)
        finally:
            if bar is not None:
                bar.close()
    summary = tune_summary(spec, study, time.perf_counter() - start)
    plots = [tune_history(out / "tune_history.png", spec, summary)]
    summary["artifacts"] = {"results": "results.csv", "study": STUDY_FILE,
                            "plots": [p.name for p in plots]}
    write_summary(out / "summary.json", summary)
    return TuneResult(summary, plots, out)


def _midpoint(bounds: ParameterRange) -> float:
    if bounds.log:
        return math.sqrt(bounds.low * bounds.high)
    return 0.5 * (bounds.low + bounds.high)


def _study(spec: TuneCampaignSpec, out: Path):
    """The study of ``out/study.log`` (created, or loaded to resume; trials left running
    by an interrupted study are marked failed)."""
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = JournalStorage(JournalFileBackend(str(out / STUDY_FILE)))
    study = optuna.create_study(storage=storage, study_name=STUDY_NAME,
                                direction=OBJECTIVES[spec.objective], load_if_exists=True,
                                sampler=optuna.samplers.TPESampler(seed=spec.seed))
    if study.direction.name.lower() != OBJECTIVES[spec.objective]:
        raise ConfigError(f"{str(out / STUDY_FILE)!r} holds a study that is "
                          f"{study.direction.name.lower()}d, not the "
                          f"{OBJECTIVES[spec.objective]}d objective {spec.objective!r}; "
                          "use another --out")
    for trial in study.get_trials(deepcopy=False):
        if trial.state == optuna.trial.TrialState.RUNNING:
            study.tell(trial.number, state=optuna.trial.TrialState.FAIL)
    return study


def _complete(study) -> int:
    import optuna

    return len(study.get_trials(deepcopy=False,
                                states=(optuna.trial.TrialState.COMPLETE,)))


def tune_summary(spec: TuneCampaignSpec, study, wall_time_s: float) -> dict:
    """The content of ``summary.json``: the best trial and every complete trial."""
    import optuna

    complete = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    best = study.best_trial if complete else None
    return {"command": "campaign tune", "objective": spec.objective,
            "direction": OBJECTIVES[spec.objective], "spec": dataclasses.asdict(spec),
            "best": None if best is None else {"trial": best.number, "value": best.value,
                                               "parameters": best.params},
            "trials": [{"trial": t.number, "value": t.value, "parameters": t.params}
                       for t in complete],
            "wall_time_s": float(wall_time_s)}


def tune_history(path, spec: TuneCampaignSpec, summary: dict) -> Path:
    """The objective of every complete trial and the best so far."""
    from matplotlib.figure import Figure

    from loco_drake import plotting

    fig = Figure(figsize=(7, 4), layout="constrained")
    ax = fig.subplots()
    trials = summary["trials"]
    numbers = [t["trial"] for t in trials]
    values = [t["value"] for t in trials]
    ax.plot(numbers, values, "o", color="tab:blue", label="trial")
    best = np.minimum.accumulate(values) if spec.objective == "dcm_error" \
        else np.maximum.accumulate(values)
    if values:
        ax.step(numbers, best, where="post", color="tab:orange", label="best so far")
    ax.set_xlabel("trial")
    ax.set_ylabel("mean DCM error RMS [m]" if spec.objective == "dcm_error"
                  else "smallest survived push [N]")
    ax.legend(loc="best", fontsize=8)
    plotting.style_axes(ax)
    ax.set_title(f"campaign tune: {spec.objective} over {', '.join(sorted(spec.parameters))}",
                 fontsize=10)
    return plotting.save_figure(fig, path)
