"""Name → experiment: the one table the command line, ``loco-drake diagram``,
``loco-drake scenarios``, the notebooks and the benchmarks use."""

from __future__ import annotations

import difflib
import importlib

from loco_drake.errors import ConfigError

#: Experiment name → ``module:attribute`` of its :class:`~.base.Experiment` (imported on use).
_EXPERIMENTS = {
    "stand": "loco_drake.experiments.stand.experiment:STAND",
    "walk": "loco_drake.experiments.walk.experiment:WALK",
    "run": "loco_drake.experiments.run.experiment:RUN",
    "pointmass-walk": "loco_drake.experiments.pointmass_walk.experiment:POINTMASS_WALK",
    "pointmass-run": "loco_drake.experiments.pointmass_run.experiment:POINTMASS_RUN",
}


def experiment_names() -> list[str]:
    """The registered experiment names."""
    return list(_EXPERIMENTS)


def get_experiment(name: str):
    """The experiment registered as ``name``.

    Raises:
        ConfigError: unknown name (the closest names listed).
    """
    if name not in _EXPERIMENTS:
        close = difflib.get_close_matches(str(name), _EXPERIMENTS, n=3)
        hint = f"; did you mean {close}?" if close else ""
        raise ConfigError(f"experiment={name!r} is not one of {experiment_names()}{hint}")
    module, attribute = _EXPERIMENTS[name].split(":")
    return getattr(importlib.import_module(module), attribute)


def make_config(experiment: str, preset: str | None = None, **overrides):
    """Shortcut: ``get_experiment(experiment).make_config(preset, **overrides)``."""
    return get_experiment(experiment).make_config(preset, **overrides)


def run(experiment: str, config, out=None, **kwargs):
    """Shortcut: :func:`~.base.run_experiment` of a registered experiment by name."""
    from loco_drake.experiments.base import run_experiment

    return run_experiment(get_experiment(experiment), config, out, **kwargs)
