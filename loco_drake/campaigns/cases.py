"""Cases of a push campaign: their parameters, stable ids, onsets and the base config.

A case is one simulation: the campaign's context (experiment, scenario, robot, simulated
time) and one push (direction, magnitude, phase, duration). Its ``case_id`` is derived
from all of them, so a rerun of the same campaign recognises a finished case, and a
campaign with another context never takes it for one of its own.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

from loco_drake.errors import ConfigError

#: The push starts in the step ``num_steps // WALK_PUSH_STEP_DIVISOR`` of a walk's plan.
WALK_PUSH_STEP_DIVISOR = 2


@dataclass(frozen=True)
class CampaignContext:
    """What every case of a campaign shares.

    Attributes:
        experiment: registered experiment name (``"stand"``, ``"walk"``).
        scenario: its preset.
        robot: the robot (bundled name or YAML path) every case simulates.
        duration: [s] simulated time of each case (``walk``: 0 ends 1.5 s after the
            final stance begins).
        settings: ``(dotted field, value)`` pairs of the experiment's config set in every
            case (the spec's ``settings``, sorted).
    """

    experiment: str
    scenario: str
    robot: str
    duration: float
    settings: tuple = ()

    def settings_dict(self) -> dict:
        """The ``settings`` as a dict."""
        return dict(self.settings)


@dataclass(frozen=True)
class PushCase:
    """One simulation of a push campaign.

    Attributes:
        context: the campaign's experiment, scenario, robot and simulated time.
        angle_deg: [deg] push direction from +x towards +y.
        force_n: [N] push magnitude.
        phase: the spec's onset (``walk``: fraction of a step; ``stand``: time [s]).
        push_start_s: [s] the onset in simulated time.
        push_duration_s: [s] push length.
        case_id: stable id derived from all the parameters above.
        seed: integer derived from ``case_id`` (seeds the case's random generators).
    """

    context: CampaignContext
    angle_deg: float
    force_n: float
    phase: float
    push_start_s: float
    push_duration_s: float
    case_id: str
    seed: int

    @property
    def chain_key(self) -> tuple[float, float, float]:
        """``(angle_deg, phase, push_duration_s)``: the cases one boundary is made of."""
        return (self.angle_deg, self.phase, self.push_duration_s)


def make_case(context: CampaignContext, angle_deg: float, force_n: float, phase: float,
              push_start_s: float, push_duration_s: float) -> PushCase:
    """The case of these parameters, with its id and seed."""
    case_id, seed = case_identity(context, angle_deg, force_n, phase, push_duration_s)
    return PushCase(context, float(angle_deg), float(force_n), float(phase),
                    float(push_start_s), float(push_duration_s), case_id, seed)


def case_identity(context: CampaignContext, angle_deg: float, force_n: float, phase: float,
                  push_duration_s: float) -> tuple[str, int]:
    """``(case_id, seed)``: a readable prefix (``a90-f150-p0.5-d0.1``) and 10 hex digits of
    the SHA-256 of every parameter (floats rounded to 1e-9), and an integer < 2**32 from
    the same digest."""
    values = [round(float(v), 9) for v in (angle_deg, force_n, phase, push_duration_s)]
    document = json.dumps([*context_identity(context), *values])
    digest = hashlib.sha256(document.encode()).hexdigest()
    prefix = "-".join(f"{tag}{value:g}" for tag, value in zip("afpd", values))
    return f"{prefix}-{digest[:10]}", int(digest[10:18], 16)


def context_identity(context: CampaignContext) -> list:
    """What identifies a campaign's context in its case ids (the settings only when there
    are any, so the ids of a campaign without settings do not depend on them)."""
    identity = [context.experiment, context.scenario, context.robot,
                round(float(context.duration), 9)]
    if context.settings:
        identity.append([[path, value] for path, value in context.settings])
    return identity


def apply_campaign_settings(config, settings: dict, name: str = "settings"):
    """``config`` with the campaign's ``settings`` (dotted fields) applied and validated;
    a ConfigError names ``settings``."""
    from loco_drake.experiments.config import apply_settings

    try:
        return apply_settings(config, settings)
    except ConfigError as exc:
        raise ConfigError(f"{name}: {exc}") from exc


def base_config(spec):
    """The campaign's base config: ``spec.scenario`` (or the experiment's default preset)
    with ``spec.settings``, ``spec.robot`` and ``spec.duration`` applied, validated, its robot config loaded
    once (so an unknown robot is named before any case runs)."""
    from loco_drake.experiments.config import apply_settings
    from loco_drake.experiments.registry import get_experiment
    from loco_drake.robots.config import load_robot_config

    config = get_experiment(spec.experiment).make_config(spec.scenario)
    config = apply_campaign_settings(config, spec.settings)
    settings = {"robot": spec.robot, "duration": spec.duration}
    config = apply_settings(config, {k: v for k, v in settings.items() if v is not None})
    load_robot_config(config.robot)
    return config


def campaign_context(spec, config) -> CampaignContext:
    """The context of the cases of ``spec`` on its ``config`` (from :func:`base_config`)."""
    return CampaignContext(spec.experiment, config.name, str(config.robot),
                           float(config.duration), tuple(sorted(spec.settings.items())))


def onsets(spec, config) -> dict[float, float]:
    """Phase → push start [s] of every phase of ``spec`` (``stand``: the phase itself,
    checked to lie before the end of the simulation; ``walk``: :func:`walk_onsets`)."""
    if spec.experiment == "walk":
        return walk_onsets(config, spec.phases)
    for i, phase in enumerate(spec.phases):
        if phase >= config.duration:
            raise ConfigError(f"phases[{i}]={phase!r} s is not before the end of the "
                              f"{config.duration:g} s simulation (duration)")
    return {float(p): float(p) for p in spec.phases}


def walk_onsets(config, phases) -> dict[float, float]:
    """Phase → push start [s] in a walk: ``plan.step_start(k) + phase * plan.step_time``
    (rounded to 1e-9 s) with the mid-walk step ``k = num_steps // 2`` of the plan of one
    ``MakeWalkingDiagram(config)`` (built once here, for the whole campaign).

    Raises:
        ConfigError: an onset at or after the end of the simulation (``duration``).
    """
    from loco_drake.experiments.walk.experiment import SETTLE_TIME_S

    plan = walk_plan(config)
    k = plan.num_steps // WALK_PUSH_STEP_DIVISOR
    end = config.duration or plan.step_start(plan.num_steps - 1) + SETTLE_TIME_S
    starts = {}
    for i, phase in enumerate(phases):
        starts[float(phase)] = round(float(plan.step_start(k) + phase * plan.step_time), 9)
        if starts[float(phase)] >= end:
            raise ConfigError(f"phases[{i}]={phase!r}: the push at t={starts[float(phase)]:g} "
                              f"s (step {k}) is not before the end of the {end:g} s "
                              "simulation (duration)")
    return starts


def walk_plan(config):
    """The (initial) footstep plan of the walking ``config``."""
    from loco_drake.experiments.walk.diagram import MakeWalkingDiagram

    return MakeWalkingDiagram(config).plan


def case_config(case: PushCase):
    """The experiment's config of ``case``: its preset with the context's settings, robot
    and simulated time and the push (force, angle, start, duration) applied, validated."""
    from loco_drake.experiments.config import apply_settings
    from loco_drake.experiments.registry import get_experiment

    context = case.context
    config = get_experiment(context.experiment).make_config(context.scenario)
    config = apply_campaign_settings(config, context.settings_dict())
    return apply_settings(config, {
        "robot": context.robot, "duration": context.duration, "push.force": case.force_n,
        "push.angle": case.angle_deg, "push.start": case.push_start_s,
        "push.duration": case.push_duration_s})


def run_case(case: PushCase) -> dict:
    """Simulate ``case`` (on a worker); its row of ``results.csv``
    (:func:`~.results.case_row`); see :func:`simulate_case`."""
    from loco_drake.campaigns.results import case_row

    return simulate_case(case, case_config, case_row)


def synchronous(config):
    """``config`` with its whole-body QP in the simulation's process: a campaign already
    gives every core a case (and its workers may not start processes of their own)."""
    import dataclasses

    if any(f.name == "pipelined_controller" for f in dataclasses.fields(config)):
        return dataclasses.replace(config, pipelined_controller=False)
    return config


def simulate_case(case, config_of, row_of) -> dict:
    """Run the experiment of ``case`` on the config ``config_of(case)`` (its QP
    :func:`synchronous`) and return
    ``row_of(case, metrics, error, wall_time_s)``; Python's and numpy's global generators are
    seeded with ``case.seed`` first. Any exception, of the config or of the simulation, is
    caught and recorded in the row's ``error``: a case never stops the campaign."""
    import random
    import time

    import numpy as np

    from loco_drake.campaigns.results import one_line
    from loco_drake.experiments.base import run_experiment
    from loco_drake.experiments.registry import get_experiment

    start = time.perf_counter()
    random.seed(case.seed)
    np.random.seed(case.seed)
    try:
        config = synchronous(config_of(case))
        result = run_experiment(get_experiment(case.context.experiment), config,
                                html=False, progress=False)
    except Exception as exc:  # noqa: BLE001 - recorded in the row
        return row_of(case, {}, f"{type(exc).__name__}: {one_line(exc)}",
                      time.perf_counter() - start)
    return row_of(case, result.metrics, None, time.perf_counter() - start)
