"""Experiments: typed configs, diagram builders, metrics and plots, run by one driver.

>>> from loco_drake.experiments import get_experiment, run_experiment
>>> walk = get_experiment("walk")
>>> config = walk.make_config("turn", duration=4.0)
>>> result = run_experiment(walk, config, "out/my_turn")   # doctest: +SKIP
"""

from loco_drake.experiments.base import Experiment, RunResult, run_experiment
from loco_drake.experiments.registry import experiment_names, get_experiment, make_config

__all__ = ["Experiment", "RunResult", "experiment_names", "get_experiment", "make_config",
           "run_experiment"]
