"""Real-time factor of the closed-loop simulations and where the time of a tick goes.

Scenarios at the project's default rates (plant 1 ms discrete SAP with the ``lagged``
approximation, whole-body QP and planners at 1 kHz, DAQP):

- **stand**: the ``stand`` experiment's ``still`` preset (both feet, DCM regulator), no push;
- **walk**: the ``flat`` walking scenario (DCM planner, swing planner, gait state machine,
  disturbance observer) from the start;
- **run**: the ``flat`` running scenario (BID planner and running gait) from the start.

The split: every Python method of the project's ``LeafSystem`` classes (the update and
output callbacks and what they call) is wrapped with a timer before the diagram is built
(Drake binds the callbacks at declaration), and their *exclusive* times are summed per
system: a controller's input evaluation that triggers a planner's output calculation is
counted for the planner.  ``controller`` is the ``WholeBodyController`` system
(of which ``QP kernel`` is ``WholeBodyControl.compute`` as it times itself); ``planners``
is every other project system (planners, gait, observer, CoM state, regulator, sources);
``plant and framework`` is the rest of the wall time: Drake's plant step (contact solve),
its scene graph, loggers and the event dispatch.  The timers add ~1 µs per wrapped call;
the split's RTF is measured in the same run.

**pipelined** (stand and walk, measured right after the synchronous run): the same run
with ``pipelined_controller=True``, the QP in a worker process that overlaps the plant
step (one control period more latency); its ``controller`` row is the in-process part
(handing the tick over and back), the QP kernel's own time is spent in the worker.

Each run is made twice: without the timers for the headline RTF (what a user sees) and
with them for the split (whose own RTF is reported too).

``plant alone``: the same plant and ground with the controller replaced by a constant
torque source (the nominal standing torques), for the cost of the simulation itself.

``closed loop / plant alone``: what the controllers cost on top of the plant, free of the
machine's speed.  The run without the timers is made in pieces of 0.5 s simulated, and the
plant alone (0.3 s from standing) is measured before the first piece and after each one;
each piece's wall time per tick over the mean of the plant alone's per step around it is
one ratio, and the row is their median (this machine's speed moves by tens of per cent
from one second to the next). ``default`` is the mode an experiment runs in unless told
(``pipelined_controller`` None: pipelined on a machine with 2 or more cores, synchronous
otherwise; running is synchronous), the other row the other mode.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import time
from collections import defaultdict
from contextlib import contextmanager, nullcontext

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import LeafSystem

import loco_drake.systems
from loco_drake.wbc.pipeline import resolve_pipelined

CONTROLLER = "WholeBodyController"
TARGET_STAND_RTF = 1.5
TARGET_WALK_RTF = 1.0
#: Targets of closed loop / plant alone per (kind, mode): the default mode, and synchronous
#: walking where it is not the default.
TARGET_PLANT_RATIO = {("walk", "default"): 1.8, ("run", "default"): 2.0,
                      ("stand", "default"): 1.4, ("walk", "synchronous"): 2.5}


def _project_systems() -> list[type]:
    """The ``LeafSystem`` subclasses defined in the project."""
    modules = [f"loco_drake.systems.{m.name}"
               for m in pkgutil.iter_modules(loco_drake.systems.__path__)]
    classes = []
    for name in modules:
        module = importlib.import_module(name)
        for _, cls in inspect.getmembers(module, inspect.isclass):
            if (issubclass(cls, LeafSystem) and cls.__module__ == name
                    and cls not in classes):
                classes.append(cls)
    return classes


class SystemTimers:
    """Exclusive wall time [s] and call count per project system class."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)
        self.calls: dict[str, int] = defaultdict(int)
        self._stack: list[float] = []

    def reset(self) -> None:
        self.seconds.clear()
        self.calls.clear()

    def wrap(self, fn, key: str):
        stack, seconds, calls, clock = self._stack, self.seconds, self.calls, time.perf_counter

        def timed(*args, **kwargs):
            t0 = clock()
            stack.append(0.0)
            try:
                return fn(*args, **kwargs)
            finally:
                child = stack.pop()
                dt = clock() - t0
                seconds[key] += dt - child
                calls[key] += 1
                if stack:
                    stack[-1] += dt

        timed.__wrapped__ = fn
        timed.__name__ = fn.__name__
        return timed


@contextmanager
def timed_systems():
    """Wrap the methods of every project system class while the block runs (build the
    diagram inside it); yields the :class:`SystemTimers`."""
    timers = SystemTimers()
    patched = []
    for cls in _project_systems():
        for name, value in list(vars(cls).items()):
            if inspect.isfunction(value) and not (name.startswith("__") and name.endswith("__")):
                setattr(cls, name, timers.wrap(value, cls.__name__))
                patched.append((cls, name, value))
    try:
        yield timers
    finally:
        for cls, name, value in patched:
            setattr(cls, name, value)


def _build(kind: str, duration: float, robot: str, pipelined: bool = False):
    """``(diagram, controller system)`` of scenario ``kind``."""
    if kind not in ("stand", "walk", "run"):
        raise ValueError(f"kind={kind!r} must be 'stand', 'walk' or 'run'")
    from loco_drake.experiments import get_experiment

    experiment = get_experiment(kind)  # the default preset: still, flat, flat
    # the mode asked for, not the machine's default
    overrides = {"robot": robot, "duration": duration, "pipelined_controller": bool(pipelined)}
    built = experiment.build(experiment.make_config(None, **overrides))
    return built.diagram, built.controller


def simulate(kind: str, duration: float, robot: str = "loco_humanoid",
             pipelined: bool = False, timed: bool = True, pieces: int = 1,
             between=None) -> dict:
    """Simulate ``kind`` for ``duration`` [s]; the wall time [s], RTF and, if ``timed``, the
    per-tick split [µs per simulated ms] from the system timers.  ``pipelined``: the QP runs
    in a worker process (the controller row is then the in-process part: handing the tick
    over and back).  ``timed=False`` runs without the timers: the RTF a user sees.

    ``pieces``: advance in that many equal pieces, calling ``between()`` (if given) before
    the first and after each one, outside the timed wall; ``piece_walls`` [s] lists their
    wall times."""
    if pieces < 1:
        raise ValueError(f"pieces={pieces!r} must be at least 1")
    with timed_systems() if timed else nullcontext() as timers:
        diagram, controller = _build(kind, duration, robot, pipelined)
        simulator = Simulator(diagram)
        simulator.Initialize()
        kernel = controller.kernel
        kernel.reset_statistics()
        if timers is not None:
            timers.reset()
        piece_walls = []
        if between is not None:
            between()
        for i in range(pieces):
            start = time.perf_counter()
            simulator.AdvanceTo(duration * (i + 1) / pieces)
            piece_walls.append(time.perf_counter() - start)
            if between is not None:
                between()
        wall = sum(piece_walls)
    ticks = duration / controller.period
    result = {"kind": kind, "robot": robot, "duration": duration, "wall": wall,
              "pipelined": pipelined, "rtf": duration / wall, "ticks": ticks,
              "failures": kernel.failures, "timed": timed, "piece_walls": piece_walls}
    if timers is None:
        return result
    total = dict(timers.seconds)
    ctrl = total.pop(CONTROLLER, 0.0)
    planners = sum(total.values())
    per_tick = 1e6 / ticks
    result.update({
        "controller_us": ctrl * per_tick,
        "kernel_us": float(np.sum(kernel.tick_times)) * per_tick,
        "planners_us": planners * per_tick,
        "plant_us": (wall - ctrl - planners) * per_tick,
        "total_us": wall * per_tick,
        "largest": sorted(total.items(), key=lambda kv: -kv[1])[:3],
    })
    return result


class PlantAlone:
    """The standing plant without the project's systems, built once: the nominal QP torques
    as a constant feed-forward and the plant's own joint PD (Drake's implicit PD actuators,
    in the contact solve) holding the nominal posture, so the robot stands on both feet as
    in the closed loop.  Each :meth:`measure` starts it again from its initial state."""

    def __init__(self, robot: str = "loco_humanoid") -> None:
        from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
        from pydrake.multibody.tree import PdControllerGains
        from pydrake.systems.framework import DiagramBuilder
        from pydrake.systems.primitives import ConstantVectorSource

        from loco_drake.robots.config import load_robot_config
        from loco_drake.robots.model import AddGround, AddHumanoid, nominal_positions
        from loco_drake.wbc.controller import WholeBodyControl
        from loco_drake.wbc.inputs import ControllerInputs

        config = load_robot_config(robot)
        kernel = WholeBodyControl(config)
        m = kernel.model
        tau = kernel.compute(ControllerInputs(m.q_nominal, np.zeros(m.num_velocities), (1, 1),
                                              [0.0, 0.0, m.mass * m.gravity])).torques
        builder = DiagramBuilder()
        plant, _ = AddMultibodyPlant(MultibodyPlantConfig(
            time_step=1e-3, discrete_contact_approximation="lagged"), builder)
        instance = AddHumanoid(plant, config)
        AddGround(plant, config)
        for index in plant.GetJointActuatorIndices(instance):
            plant.get_joint_actuator(index).set_controller_gains(
                PdControllerGains(p=1000.0, d=40.0))
        plant.Finalize()
        q0 = nominal_positions(plant, config, instance)
        plant.SetDefaultPositions(instance, q0)
        q_actuated = plant.get_actuation_input_port(instance).size()
        desired = np.concatenate([_actuated_positions(plant, instance, q0),
                                  np.zeros(q_actuated)])
        source = builder.AddSystem(ConstantVectorSource(tau))
        builder.Connect(source.get_output_port(), plant.get_actuation_input_port(instance))
        target = builder.AddSystem(ConstantVectorSource(desired))
        builder.Connect(target.get_output_port(),
                        plant.get_desired_state_input_port(instance))
        self._diagram = builder.Build()
        self._simulator = Simulator(self._diagram)
        self._initial = self._diagram.CreateDefaultContext()
        self._plant = plant
        self._pelvis = plant.GetBodyByName(config.pelvis_body, instance)

    def _pelvis_height(self) -> float:
        context = self._plant.GetMyContextFromRoot(self._simulator.get_context())
        return float(self._plant.EvalBodyPoseInWorld(context, self._pelvis).translation()[2])

    def measure(self, duration: float) -> dict:
        """Simulate ``duration`` [s] from the initial state: wall time [s], RTF, µs per
        plant step, and the pelvis height [m] at the start and the end."""
        self._simulator.get_mutable_context().SetTimeStateAndParametersFrom(self._initial)
        self._simulator.Initialize()
        height_start = self._pelvis_height()
        start = time.perf_counter()
        self._simulator.AdvanceTo(duration)
        wall = time.perf_counter() - start
        return {"duration": duration, "wall": wall, "rtf": duration / wall,
                "step_us": wall / duration * 1e-3 * 1e6, "pelvis_height_start": height_start,
                "pelvis_height": self._pelvis_height()}


def plant_alone(duration: float, robot: str = "loco_humanoid") -> dict:
    """RTF of the standing plant without the project's systems (:class:`PlantAlone`) over
    ``duration`` [s]; ``pelvis_height_start`` and ``pelvis_height`` [m] (at the end) show
    it did."""
    return PlantAlone(robot).measure(duration)


def _actuated_positions(plant, instance, q):
    """The positions of ``instance``'s actuated joints in actuator order from its ``q``."""
    full = plant.CreateDefaultContext()
    plant.SetPositions(full, instance, q)
    values = []
    for index in plant.GetJointActuatorIndices(instance):
        joint = plant.get_joint_actuator(index).joint()
        values.append(joint.GetOnePosition(full))
    return np.array(values)


def simulation_rows(res: dict, case: str | None = None, untimed: dict | None = None) -> list[dict]:
    """Rows of one timed :func:`simulate` result; ``untimed``: the same run without the
    timers, whose RTF is the headline (then the timed RTF follows as its own row)."""
    mode = ", pipelined QP" if res.get("pipelined") else ""
    case = case or f"{res['kind']}{mode}, {res['robot']}, {res['duration']:g} s"
    headline = untimed if untimed is not None else res
    rows = [{"case": case, "metric": "real-time factor (simulated / wall time)", "unit": "×",
             "value": headline["rtf"]}]
    target = {"stand": TARGET_STAND_RTF, "walk": TARGET_WALK_RTF}.get(res["kind"])
    if target is not None:
        rows[0].update(target=f"≥ {target}", target_met=headline["rtf"] >= target)
    if untimed is not None:
        rows[0]["note"] = f"without the split timers; QP failures {untimed['failures']}"
        rows.append({"case": case, "metric": "real-time factor with the split timers",
                     "unit": "×", "value": res["rtf"]})
    parts = [("wall time per tick (1 ms simulated)", "total_us"),
             ("  plant step and framework", "plant_us"),
             ("  controller system (WholeBodyController)", "controller_us"),
             ("    of which QP kernel WholeBodyControl.compute", "kernel_us"),
             ("  planners and other project systems", "planners_us")]
    for metric, key in parts:
        rows.append({"case": case, "metric": metric, "unit": "µs/tick", "value": res[key]})
    largest = ", ".join(f"{k} {v / res['ticks'] * 1e6:.0f}" for k, v in res["largest"])
    rows[-1]["note"] = f"largest (µs/tick): {largest or 'none'}; QP failures {res['failures']}"
    return rows


def interleaved(kind: str, duration: float, alone: PlantAlone, chunks: int,
                alone_duration: float, robot: str = "loco_humanoid",
                pipelined: bool = False) -> dict:
    """Untimed :func:`simulate` of ``kind`` in ``chunks`` equal pieces, the plant alone
    (``alone``, ``alone_duration`` [s] from its start each time) measured before the first
    piece and after every piece.

    Each piece's wall time per tick over the mean of the plant alone's per step just before
    and just after it is one ratio; ``ratio`` is their median.  On a machine whose speed
    moves by tens of per cent from one second to the next, pairing each piece with the
    plant alone measured around it, and taking the median, keeps one slow second out of the
    result.  Returns :func:`simulate`'s untimed result plus ``ratio``, ``ratios``,
    ``tick_us`` (per piece) and ``alone_us`` (the ``chunks + 1`` plant-alone figures)."""
    alone_us = []
    result = simulate(kind, duration, robot, pipelined, timed=False, pieces=chunks,
                      between=lambda: alone_us.append(alone.measure(alone_duration)["step_us"]))
    ticks_per_piece = result["ticks"] / chunks
    tick_us = [wall / ticks_per_piece * 1e6 for wall in result["piece_walls"]]
    ratios = [tick / (0.5 * (alone_us[i] + alone_us[i + 1])) for i, tick in enumerate(tick_us)]
    result.update(ratio=float(np.median(ratios)), ratios=ratios, tick_us=tick_us,
                  alone_us=alone_us)
    return result


def plant_ratio_row(kind: str, mode: str, res: dict) -> dict:
    """The row ``closed loop / plant alone`` of an :func:`interleaved` result ``res`` in
    ``mode`` (:func:`mode_name`): the median of its pieces' ratios."""
    tick_us = res["wall"] / res["ticks"] * 1e6
    ratio = res["ratio"]
    alone = res["alone_us"]
    row = {"case": f"{kind}, {mode}", "metric": "closed loop / plant alone", "unit": "×",
           "value": ratio,
           "note": f"{tick_us:.1f} µs per tick over the plant alone's {np.median(alone):.1f} "
                   f"µs per step (median; {min(alone):.1f}–{max(alone):.1f}); median of "
                   f"{len(res['ratios'])} interleaved ratios "
                   f"[{', '.join(f'{r:.3f}' for r in res['ratios'])}] "
                   f"({res['robot']}, {res['duration']:g} s); QP failures {res['failures']}"}
    targets = [TARGET_PLANT_RATIO.get((kind, word)) for word in mode.replace("(", " ")
               .replace(")", " ").split()]
    target = next((t for t in targets if t is not None), None)
    if target is not None:
        row.update(target=f"≤ {target}", target_met=ratio <= target)
        if mode.startswith("default") and (kind, "synchronous") in TARGET_PLANT_RATIO:
            row["note"] += f"; synchronous target ≤ {TARGET_PLANT_RATIO[(kind, 'synchronous')]}"
    return row


def mode_name(kind: str, pipelined: bool) -> str:
    """The mode of a ratio row: ``"default (pipelined)"`` or ``"default (synchronous)"``
    for the mode an experiment runs in unless told (pipelined with 2 or more cores), else
    ``"pipelined"`` or ``"synchronous"``."""
    name = "pipelined" if pipelined else "synchronous"
    default = resolve_pipelined(None)
    return f"default ({name})" if pipelined == default else name


def run(quick: bool) -> list[dict]:
    """RTF and tick split of standing, walking and running; the plant alone."""
    durations = {"stand": 0.05, "walk": 0.05, "run": 0.05} if quick else \
        {"stand": 4.0, "walk": 4.0, "run": 3.0}
    piece = 0.025 if quick else 0.5  # [s] simulated per interleaved piece
    alone_duration = 0.02 if quick else 0.3
    alone = PlantAlone()
    # The first plant-alone run in a process measured a few per cent slower than the next
    # ones (first-use allocation and caches): warm up before the first denominator.
    alone.measure(0.05 if quick else 0.5)
    rows = []
    for kind, duration in durations.items():
        chunks = max(1, round(duration / piece))
        # each run twice, without the timers (the RTF, interleaved with the plant alone for
        # the ratio) and with them (the split)
        sync = interleaved(kind, duration, alone, chunks, alone_duration)
        rows += simulation_rows(simulate(kind, duration), untimed=sync)
        rows.append(plant_ratio_row(kind, mode_name(kind, False), sync))
        # The same runs with the QP in a second process, right after.
        piped = interleaved(kind, duration, alone, chunks, alone_duration, pipelined=True)
        rows += simulation_rows(simulate(kind, duration, pipelined=True), untimed=piped)
        rows.append(plant_ratio_row(kind, mode_name(kind, True), piped))
        rows.append({"case": f"{kind}, loco_humanoid, {duration:g} s",
                     "metric": "real-time factor, pipelined QP vs synchronous",
                     "unit": "×", "value": piped["rtf"] / sync["rtf"],
                     "note": "pipelined: the QP in a worker process overlapping the plant "
                             "step, one control period more latency; both without the "
                             "split timers"})
    alone = alone.measure(0.05 if quick else 2.0)
    rows.append({"case": f"plant alone, loco_humanoid, {alone['duration']:g} s",
                 "metric": "real-time factor, constant torques (no controller)", "unit": "×",
                 "value": alone["rtf"],
                 "note": f"joint PD in the plant; pelvis from {alone['pelvis_height_start']:.3f} "
                         f"to {alone['pelvis_height']:.3f} m"})
    rows.append({"case": f"plant alone, loco_humanoid, {alone['duration']:g} s",
                 "metric": "wall time per plant step (1 ms)", "unit": "µs/tick",
                 "value": alone["step_us"]})
    return rows


if __name__ == "__main__":
    for row in run(quick=False):
        print(row)
