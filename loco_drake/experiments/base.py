"""The experiment protocol and the one driver that runs every experiment.

An :class:`Experiment` knows its typed config (and the named presets of it shipped as YAML
in ``presets/<experiment>/``), how to build its diagram, how to read its logs, compute its
metrics and draw its plots. :func:`run_experiment` does the rest, the same for all:

1. check the config and ``--out`` (before anything is simulated), then let the experiment
   :meth:`~Experiment.prepare` it: the config actually simulated and extra metrics (the
   default changes nothing; ``pointmass-run``'s ``max-down-force`` runs its bisection there
   and simulates the strongest survived force; the extra metrics are merged into the
   run's, with ``wall_time_total_s`` = prepare plus simulation);
2. build the diagram, simulate with progress, stopping early on the experiment's own stop
   rule (a fall) or on a failure: a Drake or solver error, an error of a system while
   stepping (e.g. a dead controller worker) or a non-finite state;
3. collect the logs and compute the metrics, with the shared keys (``command``,
   ``scenario``, ``robot``, ``completed``, ``failure``, timing);
4. write plots, ``log.npz``, ``replay.html`` and ``metrics.json`` into a temporary
   directory that replaces ``--out`` as a whole (:class:`~.output.ResultDirectory`).

A run that failed still writes a complete ``metrics.json`` with ``completed: false`` and the
failure's message and time; SIGINT leaves ``--out`` as it was.
"""

from __future__ import annotations

import contextlib
import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from loco_drake.errors import ConfigError, LocoDrakeError
from loco_drake.experiments.config import apply_settings, check_duration, load_config
from loco_drake.experiments.metrics import timing_metrics
from loco_drake.experiments.output import ResultDirectory, save_signal_log, write_metrics
from loco_drake.experiments.progress import NoProgress, ProgressBar

#: Folder of the preset YAML files, one subfolder per experiment.
PRESETS_DIR = Path(__file__).parent / "presets"
#: Longest simulated time [s] between two progress updates and stop checks.
MAX_CHUNK_S = 0.25
#: Exceptions of a simulation step that mean "the simulation failed" (not a bug of the
#: caller's input): Drake's solver and integrator errors are RuntimeErrors, systems raise
#: ValueError/ArithmeticError subclasses on non-finite data.
SIMULATION_ERRORS = (RuntimeError, ValueError, ArithmeticError, LocoDrakeError)


class Experiment:
    """An experiment: a typed config, a diagram builder, metrics and plots.

    Subclasses set the class attributes and implement :meth:`build`, :meth:`collect`,
    :meth:`metrics` and :meth:`plots`; the other hooks have defaults.

    Attributes:
        name: registry and command-line name (``"walk"``, ``"pointmass-walk"``).
        command: the ``command`` key of the metrics (``"pointmass walk"``).
        config_type: the config dataclass (has ``name``, ``description``, ``validate()``).
        summary: one line for ``loco-drake scenarios``.
        check_interval: [s] simulated time between stop checks (None: 1/100 of the
            duration, at most :data:`MAX_CHUNK_S`).
        diagram_preset: the preset ``loco-drake diagram`` renders (None: the default).
    """

    name: str = ""
    command: str = ""
    config_type: type = None
    summary: str = ""
    check_interval: float | None = None
    diagram_preset: str | None = None

    # ---------------------------------------------------------------- configs
    def presets(self) -> dict[str, Path]:
        """Preset name → YAML file, sorted by name with ``flat`` (or the default) first."""
        folder = PRESETS_DIR / self.name
        files = {p.stem: p for p in sorted(folder.glob("*.yaml"))}
        first = self.default_preset()
        return dict(sorted(files.items(), key=lambda kv: (kv[0] != first, kv[0])))

    def default_preset(self) -> str:
        """The preset run without ``--scenario``."""
        return "flat"

    def make_config(self, preset: str | None = None, **overrides):
        """The config of ``preset`` (default :meth:`default_preset`) with top-level fields
        replaced by ``overrides``, validated."""
        preset = self.default_preset() if preset is None else preset
        presets = self.presets()
        if preset not in presets:
            raise ConfigError(f"scenario={preset!r} is not one of {list(presets)} "
                              f"(experiment {self.name})")
        config = load_config(self.config_type, presets[preset])
        config = dataclasses.replace(config, name=preset)
        return self.with_overrides(config, **overrides)

    def load_config(self, path, **overrides):
        """A config from a user's YAML file (onto the defaults), named after the file
        unless it sets ``name``; ``overrides`` as in :meth:`make_config`."""
        config = load_config(self.config_type, path)
        if config.name == self.config_type().name:
            config = dataclasses.replace(config, name=Path(path).stem)
        return self.with_overrides(config, **overrides)

    def with_overrides(self, config, **overrides):
        """``config`` with fields replaced, validated: a value for a nested config is either
        the config itself or a mapping of some of its fields
        (``make_config("turn", dcm={"k_xi": 4.0})``); unknown names raise ConfigError."""
        return apply_settings(config, dict(_dotted(overrides, config)))

    def descriptions(self) -> dict[str, str]:
        """Preset name → its one-line description."""
        return {name: load_config(self.config_type, path).description
                for name, path in self.presets().items()}

    # ---------------------------------------------------------------- hooks
    def prepare(self, config):
        """Run before building: ``(config to simulate, extra metrics)`` (e.g. a search
        whose final run is the one simulated). Default: ``(config, {})``."""
        return config, {}

    def build(self, config, meshcat=None):
        """The built diagram (an object with ``diagram`` and, for replays, ``visualizer``)."""
        raise NotImplementedError

    def diagram(self):
        """The Diagram of :attr:`diagram_preset` (for ``loco-drake diagram``)."""
        return self.build(self.make_config(self.diagram_preset)).diagram

    def end_time(self, config, built) -> float:
        """[s] simulated end time."""
        return float(config.duration)

    def configure_simulator(self, config, built, simulator) -> None:
        """Set the integrator or a monitor before ``Initialize`` (default: nothing)."""

    def should_stop(self, config, built, root_context) -> bool:
        """Checked every :attr:`check_interval`: end the run early (e.g. fallen)."""
        return False

    def collect(self, config, built, root_context):
        """The run's log (an object with ``t`` and ``arrays()``)."""
        raise NotImplementedError

    def metrics(self, config, built, log, root_context) -> dict:
        """The experiment's metrics (the shared keys are added by the driver)."""
        raise NotImplementedError

    def plots(self, out: Path, config, built, log, metrics: dict) -> list:
        """Write the plots into ``out``; return their paths."""
        return []

    def log_arrays(self, config, built, log) -> dict:
        """Arrays saved in ``log.npz``."""
        return log.arrays()

    def robot_name(self, config, built) -> str:
        """The ``robot`` key of the metrics."""
        return built.robot_config.name

    def wants_meshcat(self) -> bool:
        """The builder records a replay into a Meshcat (else :meth:`write_replay` draws
        it from the log)."""
        return True

    def write_replay(self, path: Path, config, built, log, meshcat) -> Path | None:
        """Write ``replay.html`` (default: the recording of ``built.visualizer``)."""
        if meshcat is None or getattr(built, "visualizer", None) is None:
            return None
        from loco_drake.systems.replay import save_replay_html

        return save_replay_html(built.visualizer, meshcat, path)

    def label(self, config) -> str:
        """Progress label."""
        return f"{self.command} {config.name}"


class PointMassExperiment(Experiment):
    """An experiment of the point-mass biped: no robot model (``robot`` is
    ``"pointmass"``), the replay is drawn from the log by :meth:`write_replay`."""

    def robot_name(self, config, built) -> str:
        return "pointmass"

    def wants_meshcat(self) -> bool:
        return False


def _dotted(overrides: dict, config, prefix: str = ""):
    """``(dotted path, value)`` pairs of ``overrides``; a mapping given for a nested
    dataclass field is flattened into its fields."""
    for key, value in overrides.items():
        current = getattr(config, key, None)
        if isinstance(value, dict) and dataclasses.is_dataclass(current):
            yield from _dotted(value, current, f"{prefix}{key}.")
        else:
            yield f"{prefix}{key}", value


@dataclass
class RunResult:
    """What :func:`run_experiment` produced.

    Attributes:
        metrics: the metrics (also in ``out/metrics.json`` when written).
        completed: the simulation reached its end time (or the experiment's stop rule).
        failure: one-line message of the failure when not completed.
        failure_time_s: [s] simulated time of the failure.
        out: the result directory, or None.
    """

    experiment: Experiment
    config: object
    built: object
    log: object
    metrics: dict
    wall_time_s: float
    completed: bool
    failure: str | None
    failure_time_s: float | None
    out: Path | None


def run_experiment(experiment: Experiment, config, out=None, *, html: bool = True,
                   progress: bool = True, meshcat=None) -> RunResult:
    """Simulate ``config`` of ``experiment``; with ``out`` write the result directory.

    Args:
        experiment: the experiment.
        config: its config (validated here again).
        out: result directory (replaced as a whole at the end), or None.
        html: write ``replay.html`` (with ``out``).
        progress: show progress on stderr.
        meshcat: a Meshcat to show the run in live (recorded into it too).

    Returns:
        The :class:`RunResult`; a failed simulation has ``completed=False`` (not raised).

    Raises:
        ConfigError: invalid config or ``out`` (before anything is simulated).
    """
    config.validate()
    with ResultDirectory(out) if out is not None else contextlib.nullcontext() as written:
        start = time.perf_counter()
        config, extra = experiment.prepare(config)
        prepared_s = time.perf_counter() - start
        live = meshcat is not None
        if meshcat is None and html and out is not None and experiment.wants_meshcat():
            meshcat = _recording_meshcat()
        built = experiment.build(config, meshcat if experiment.wants_meshcat() else None)
        if live and getattr(built, "visualizer", None) is not None:
            built.visualizer.StartRecording(set_transforms_while_recording=True)
        simulator, wall, failure, t_fail = _simulate(experiment, config, built, progress)
        root = simulator.get_context()
        log = experiment.collect(config, built, root)
        metrics = _metrics(experiment, config, built, log, root, wall, failure, t_fail,
                           dict(extra, wall_time_total_s=prepared_s + wall) if extra else {})
        if written is not None:
            _write(written.path, experiment, config, built, log, metrics,
                   meshcat if html else None, html)
            written.commit()
    return RunResult(experiment, config, built, log, metrics, wall, failure is None, failure,
                     t_fail, Path(out) if out is not None else None)


def _recording_meshcat():
    """A Meshcat that only records the replay: its server's address is not announced."""
    import logging

    from pydrake.geometry import Meshcat

    drake_log = logging.getLogger("drake")
    level = drake_log.level
    drake_log.setLevel(logging.WARNING)
    try:
        return Meshcat()
    finally:
        drake_log.setLevel(level)


def _simulate(experiment, config, built, progress: bool):
    """Advance to the end time in chunks; returns ``(simulator, wall_s, failure, t)``."""
    from pydrake.systems.analysis import Simulator, SimulatorStatus

    simulator = Simulator(built.diagram)
    experiment.configure_simulator(config, built, simulator)
    end = check_duration("duration", experiment.end_time(config, built))
    chunk = experiment.check_interval or min(end / 100.0, MAX_CHUNK_S)
    terminated = SimulatorStatus.ReturnReason.kReachedTerminationCondition
    context = simulator.get_context()
    failure = None
    bar = ProgressBar(end, experiment.label(config)) if progress else NoProgress()
    start = time.perf_counter()
    with bar:
        try:
            simulator.Initialize()
            t = context.get_time()
            while t < end:
                t = min(t + chunk, end)
                status = simulator.AdvanceTo(t)
                bar.update(context.get_time())
                if not _state_is_finite(context):
                    failure = f"the state became non-finite (NaN or inf) by t={t:g} s"
                    break
                if status.reason() == terminated or experiment.should_stop(config, built,
                                                                           context):
                    break
        except SIMULATION_ERRORS as exc:
            failure = _one_line(exc)
    return simulator, time.perf_counter() - start, failure, \
        (context.get_time() if failure else None)


def _state_is_finite(context) -> bool:
    if context.num_continuous_states() and not np.isfinite(
            context.get_continuous_state_vector().CopyToVector()).all():
        return False
    discrete = context.get_discrete_state()
    return all(np.isfinite(discrete.get_vector(i).value()).all()
               for i in range(discrete.num_groups()))


def _metrics(experiment, config, built, log, root, wall, failure, t_fail,
             extra: dict | None = None) -> dict:
    """The experiment's metrics with the shared keys (and the ``extra`` ones of
    :meth:`Experiment.prepare`); after a failure, whatever of them can still be computed
    (at least the shared keys)."""
    try:
        metrics = experiment.metrics(config, built, log, root)
    except Exception as exc:
        if failure is None:
            raise
        metrics = {"metrics_error": _one_line(exc)}
    t = np.asarray(getattr(log, "t", ()), dtype=float)
    sim_time = float(t[-1]) if t.size else float(root.get_time())
    shared = {"command": experiment.command, "scenario": config.name,
              "robot": _robot_name(experiment, config, built),
              "completed": failure is None,
              "failure": None if failure is None else {"message": failure, "time_s": t_fail}}
    return {**shared, **metrics, **(extra or {}), **timing_metrics(sim_time, wall)}


def _robot_name(experiment, config, built) -> str:
    try:
        return experiment.robot_name(config, built)
    except AttributeError:
        return str(getattr(config, "robot", ""))


def _write(path: Path, experiment, config, built, log, metrics: dict, meshcat,
           html: bool = True) -> None:
    plots = experiment.plots(path, config, built, log, metrics) if len(log.t) > 1 else []
    artifacts = {"plots": [Path(p).name for p in plots],
                 "log": save_signal_log(path / "log.npz",
                                        **experiment.log_arrays(config, built, log)).name,
                 "html": None}
    replay = experiment.write_replay(path / "replay.html", config, built, log, meshcat) \
        if html and len(log.t) > 1 else None
    if replay is not None:
        artifacts["html"] = Path(replay).name
    metrics["artifacts"] = artifacts
    write_metrics(path / "metrics.json", metrics)


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 400 else text[:397] + "..."
