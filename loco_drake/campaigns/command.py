"""``loco-drake campaign push`` and ``campaign random``: the command line of the campaigns.

The spec comes from ``--spec FILE.yaml`` (fields onto the defaults of
:class:`~.spec.PushCampaignSpec`), the options replace its fields. Exit codes: 0 every case
finished (falls are results), 1 some case was recorded with an error (one line; the rows
are in ``results.csv``), 2 bad spec or option (one line ``loco-drake: error: ...``), 130
SIGINT (the rows written so far stay; a rerun with the same ``--out`` goes on from them).
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

from loco_drake.errors import ConfigError

DESCRIPTION = ("Push the robot of an experiment at every direction, magnitude (a grid, or a "
               "bisection per direction), onset phase and push duration, on Dask; one row "
               "per finished case in OUT/results.csv, then OUT/summary.json and the "
               "push-recovery plots. A rerun into the same --out skips the finished cases.")


def given_options(args, spec, names) -> dict:
    """The fields of ``spec`` that the options ``names`` of ``args`` replace (those given),
    with ``--set`` merged into the spec's own ``settings``."""
    from loco_drake.campaigns.spec import parse_setting

    fields = {name: getattr(args, name) for name in names if getattr(args, name) is not None}
    if getattr(args, "settings", None):
        fields["settings"] = {**spec.settings,
                              **dict(parse_setting("--set", text) for text in args.settings)}
    return fields


def add_context_options(parser, experiments: str) -> None:
    """``--experiment``, ``--scenario``, ``--robot`` and ``--duration``."""
    parser.add_argument("--experiment", help=experiments)
    parser.add_argument("--scenario", help="the experiment's preset (default: its default)")
    parser.add_argument("--robot", help="robot YAML or bundled robot name")
    parser.add_argument("--duration", type=float, help="simulated time of each case [s]")


def add_settings_option(parser) -> None:
    """``--set FIELD=VALUE`` (repeatable) into ``args.settings``."""
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                        dest="settings", help="a dotted field of the experiment's config set "
                        "in every case (repeatable), e.g. dcm.step_adjustment=false")


def add_cluster_options(parser, retries: bool = True) -> None:
    """``--workers N`` or ``--scheduler ADDRESS``, and ``--max-retries``."""
    cluster = parser.add_mutually_exclusive_group()
    cluster.add_argument("--workers", type=int,
                         help="worker processes of the local cluster (default: the cores)")
    cluster.add_argument("--scheduler", metavar="ADDRESS",
                         help="use the Dask scheduler at ADDRESS (e.g. tcp://host:8786)")
    if retries:
        parser.add_argument("--max-retries", type=int,
                            help="resubmissions of a case whose worker died or that raised")


def add_campaign_parser(subparsers, parser_class) -> None:
    """Add ``campaign push``, ``random`` and ``tune`` to ``subparsers`` (sub-subparsers made
    with ``parser_class``)."""
    campaign = subparsers.add_parser("campaign", help="robustness campaigns on Dask")
    kinds = campaign.add_subparsers(dest="campaign", required=True, parser_class=parser_class)
    push = kinds.add_parser("push", help="push-recovery map of stand or walk",
                            description=DESCRIPTION)
    add_context_options(push, "stand or walk")
    directions = push.add_mutually_exclusive_group()
    directions.add_argument("--directions", type=int,
                            help="N directions evenly around the robot from +x (default 8)")
    directions.add_argument("--angles", help="push directions [deg] from +x towards +y, "
                                             "comma-separated")
    magnitudes = push.add_mutually_exclusive_group()
    magnitudes.add_argument("--magnitudes", help="push forces [N], comma-separated")
    magnitudes.add_argument("--bisect", metavar="LOW:HIGH:TOL[:MAX]",
                            help="per direction, bisect the strongest survived push [N]")
    push.add_argument("--phases", help="push onsets, comma-separated: walk: fractions of "
                                       "the mid-walk step in [0, 1); stand: times [s]")
    push.add_argument("--push-durations", help="push lengths [s], comma-separated")
    add_settings_option(push)
    push.add_argument("--spec", type=Path, help="a campaign spec YAML file")
    add_cluster_options(push)
    push.add_argument("--out", type=Path, required=True, help="the campaign's directory")
    add_random_parser(kinds)
    add_tune_parser(kinds)


RANDOM_DESCRIPTION = ("Monte-Carlo over model and world errors: SAMPLES runs of an "
                      "experiment, each with its own draw of the distributions of the spec "
                      "(dotted fields of the experiment's config, e.g. errors.mass_scale), "
                      "on Dask; one row per finished case in OUT/results.csv, then "
                      "OUT/summary.json (survival rate, error distributions) and the "
                      "histograms. A rerun into the same --out skips the finished cases.")


def add_random_parser(kinds) -> None:
    """Add ``campaign random`` to the campaign kinds ``kinds``."""
    random = kinds.add_parser("random", help="Monte-Carlo over model and world errors",
                              description=RANDOM_DESCRIPTION)
    random.add_argument("--spec", type=Path, required=True,
                        help="the campaign spec YAML file (its distributions)")
    add_context_options(random, "walk")
    random.add_argument("--samples", type=int, help="runs of the campaign")
    random.add_argument("--seed", type=int, help="the campaign's seed")
    add_settings_option(random)
    add_cluster_options(random)
    random.add_argument("--out", type=Path, required=True, help="the campaign's directory")


TUNE_DESCRIPTION = ("An Optuna study over dotted fields of the experiment's config (the spec's "
                    "parameters and their ranges): each trial runs its cases on Dask, "
                    "dcm_error: the mean DCM error of walks under the spec's model errors "
                    "(minimised), smallest_push: the smallest survived push over the "
                    "directions (maximised). The study is OUT/study.log: a rerun resumes "
                    "it; OUT/summary.json has the best trial.")


def add_tune_parser(kinds) -> None:
    """Add ``campaign tune`` to the campaign kinds ``kinds``."""
    tune = kinds.add_parser("tune", help="Optuna study of config fields on Dask",
                            description=TUNE_DESCRIPTION)
    tune.add_argument("--spec", type=Path, required=True,
                      help="the study's spec YAML file (objective, parameters)")
    tune.add_argument("--trials", type=int, help="complete trials the study should have")
    tune.add_argument("--seed", type=int, help="seed of the sampler and the error draws")
    add_cluster_options(tune, retries=False)
    tune.add_argument("--out", type=Path, required=True, help="the study's directory")


def tune_spec(args):
    """The :class:`~.tune.TuneCampaignSpec` of ``--spec`` and the options."""
    from loco_drake.campaigns.spec import load_spec
    from loco_drake.campaigns.tune import TuneCampaignSpec

    spec = load_spec(TuneCampaignSpec, args.spec)
    return dataclasses.replace(spec, **given_options(args, spec, ("trials", "seed")))


def random_spec(args):
    """The :class:`~.random_spec.RandomCampaignSpec` of ``--spec`` and the options.

    Raises:
        ConfigError: an unreadable or invalid spec or option.
    """
    from loco_drake.campaigns.random_spec import RandomCampaignSpec
    from loco_drake.campaigns.spec import load_spec

    spec = load_spec(RandomCampaignSpec, args.spec)
    return dataclasses.replace(spec, **given_options(args, spec, (
        "experiment", "scenario", "robot", "samples", "seed", "duration", "max_retries")))


def campaign_spec(args):
    """The :class:`~.spec.PushCampaignSpec` of ``--spec`` and the options.

    Raises:
        ConfigError: no experiment, an unreadable option value or an invalid spec.
    """
    from loco_drake.campaigns.spec import BisectionSpec, PushCampaignSpec, load_spec

    if args.spec is None and args.experiment is None:
        raise ConfigError("--experiment (stand or walk) or --spec FILE.yaml is required")
    spec = load_spec(PushCampaignSpec, args.spec) if args.spec is not None \
        else PushCampaignSpec()
    fields = given_options(args, spec, ("experiment", "scenario", "robot", "duration",
                                        "max_retries"))
    if args.directions is not None:
        fields.update(directions=args.directions, angles=[])
    if args.angles is not None:
        fields.update(angles=parse_floats("--angles", args.angles), directions=None)
    if args.magnitudes is not None:
        fields.update(magnitudes=parse_floats("--magnitudes", args.magnitudes),
                      bisection=None)
    if args.bisect is not None:
        fields.update(bisection=BisectionSpec(*_bisection(args.bisect)), magnitudes=[])
    if args.phases is not None:
        fields["phases"] = parse_floats("--phases", args.phases)
    if args.push_durations is not None:
        fields["durations"] = parse_floats("--push-durations", args.push_durations)
    return dataclasses.replace(spec, **fields)


def parse_floats(option: str, text: str) -> list[float]:
    """``"1, 2.5,3"`` → ``[1.0, 2.5, 3.0]``; ConfigError naming ``option`` otherwise."""
    values = []
    for item in text.split(","):
        try:
            values.append(float(item))
        except ValueError:
            raise ConfigError(f"{option}={text!r}: {item.strip()!r} is not a number") from None
    return values


def _bisection(text: str) -> list:
    values = text.split(":")
    if len(values) not in (3, 4):
        raise ConfigError(f"--bisect={text!r} must be LOW:HIGH:TOL or LOW:HIGH:TOL:MAX [N]")
    return parse_floats("--bisect", ",".join(values))


def run_campaign(args) -> int:
    """Run ``campaign push`` or ``campaign random`` from parsed ``args``; returns the exit
    code."""
    from loco_drake.campaigns.campaign import run_push_campaign, run_random_campaign

    if args.campaign == "tune":
        from loco_drake.campaigns.tune import run_tune_campaign

        result = run_tune_campaign(tune_spec(args), args.out, workers=args.workers,
                                   scheduler=args.scheduler)
        print_tune_summary(result.summary, result.out)
        return 0
    if args.campaign == "random":
        result = run_random_campaign(random_spec(args), args.out, workers=args.workers,
                                     scheduler=args.scheduler)
        print_random_summary(result.summary, result.out)
    else:
        result = run_push_campaign(campaign_spec(args), args.out, workers=args.workers,
                                   scheduler=args.scheduler)
        print_summary(result.summary, result.out)
    errors = result.summary["counts"]["errors"]
    if errors:
        print(f"loco-drake: {errors} case(s) recorded with an error "
              f"(see {result.out}/results.csv)", file=sys.stderr)
        return 1
    return 0


def print_summary(summary: dict, out: Path) -> None:
    """The counts, one line per boundary, and the files written."""
    counts, context = summary["counts"], summary["context"]
    print(f"campaign push {context['experiment']} {context['scenario']}: {counts['cases']} "
          f"cases ({counts['ran']} ran, {counts['resumed']} resumed), {counts['survived']} "
          f"survived, {counts['fell']} not survived, {counts['errors']} errors; "
          f"{summary['workers']} workers, {summary['wall_time_s']:.1f} s")
    for b in summary["boundaries"]:
        print(f"  {b['angle_deg']:6.1f} deg, phase {b['phase']:g}, push {b['push_duration_s']:g}"
              f" s: survived {_force(b['survived_n'])}, failed {_force(b['failed_n'])}")
    plots = len(summary.get("artifacts", {}).get("plots", []))
    print(f"wrote {out}/results.csv, {out}/summary.json and {plots} plots")


def print_tune_summary(summary: dict, out: Path) -> None:
    """The best trial and the files written."""
    best = summary["best"]
    print(f"campaign tune {summary['objective']} ({summary['direction']}): "
          f"{len(summary['trials'])} complete trials, {summary['wall_time_s']:.1f} s")
    if best is not None:
        values = ", ".join(f"{k}={v:.4g}" for k, v in sorted(best["parameters"].items()))
        print(f"  best: trial {best['trial']}, {best['value']:.4g} at {values}")
    print(f"wrote {out}/study.log, {out}/results.csv, {out}/summary.json and "
          f"{len(summary['artifacts']['plots'])} plots")


def print_random_summary(summary: dict, out: Path) -> None:
    """The counts, the survival rate, one line per error distribution, the files."""
    counts, context = summary["counts"], summary["context"]
    rate = summary["survival_rate"]
    print(f"campaign random {context['experiment']} {context['scenario']}: {counts['cases']} "
          f"cases ({counts['ran']} ran, {counts['resumed']} resumed), {counts['survived']} "
          f"survived ({'-' if rate is None else f'{100 * rate:.1f} %'}), {counts['errors']} "
          f"errors; {summary['workers']} workers, {summary['wall_time_s']:.1f} s")
    for key, stats in summary["metrics"].items():
        if stats is not None:
            print(f"  {key}: median {stats['median']:.4g}, p95 {stats['p95']:.4g}, max "
                  f"{stats['max']:.4g} (over {stats['count']} completed)")
    plots = len(summary.get("artifacts", {}).get("plots", []))
    print(f"wrote {out}/results.csv, {out}/summary.json and {plots} plots")


def _force(value) -> str:
    return "-" if value is None else f"{value:.0f} N"
