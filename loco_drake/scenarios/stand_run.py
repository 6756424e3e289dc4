"""Run a standing-balance scenario: metrics, plots, replay and signal log; push bisection."""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator

from loco_drake.scenarios.output import (
    controller_metrics,
    fall_detected,
    replay_meshcat,
    simulate_with_progress,
    timing_metrics,
    write_run_outputs,
)
from loco_drake.scenarios.stand import MakeStandDiagram, StandDiagram, StandScenario
from loco_drake.tools.validation import check_choice, check_positive


@dataclass
class StandLog:
    """Signals of a run sampled at the times ``t`` (T,)."""

    t: np.ndarray
    state: np.ndarray
    com: np.ndarray
    com_velocity: np.ndarray
    dcm: np.ndarray
    com_reference: np.ndarray
    force_desired: np.ndarray
    foot_wrenches: np.ndarray
    actuation: np.ndarray
    qp_success: np.ndarray
    push: np.ndarray

    def arrays(self) -> dict:
        """The signals as a dict (for ``save_signal_log``)."""
        return dict(self.__dict__)


def simulate_stand(scenario: StandScenario, meshcat=None, progress: bool = True):
    """Simulate ``scenario``; return ``(built, log, wall_time_s, simulator)``."""
    built = MakeStandDiagram(scenario, meshcat)
    simulator = Simulator(built.diagram)
    simulator.Initialize()
    if progress:
        wall = simulate_with_progress(simulator, scenario.duration, f"stand {scenario.name}")
    else:
        start = time.perf_counter()
        simulator.AdvanceTo(scenario.duration)
        wall = time.perf_counter() - start
    return built, _collect_log(built, simulator.get_context()), wall, simulator


def _collect_log(built: StandDiagram, root_context) -> StandLog:
    data = {k: v.FindLog(root_context) for k, v in built.logs.items()}
    t = data["state"].sample_times()
    n = t.size

    def rows(name):
        return data[name].data().T[:n]

    com_dcm = rows("com_dcm")
    return StandLog(
        t=t, state=rows("state"), com=com_dcm[:, 0:3], com_velocity=com_dcm[:, 3:6],
        dcm=com_dcm[:, 6:9], com_reference=np.tile(built.com_reference, (n, 1)),
        force_desired=rows("force_desired"), foot_wrenches=rows("foot_wrenches"),
        actuation=rows("actuation"), qp_success=rows("qp_diagnostics")[:, 0],
        push=rows("push"))


def compute_metrics(scenario: StandScenario, built: StandDiagram, log: StandLog,
                    wall: float, root_context) -> dict:
    """The CONTRACT metrics of a standing run plus its own figures."""
    fell, fall_time = fall_detected(log.t, log.com[:, 2], scenario.fall_height)
    kernel = built.controller.kernel
    error = log.com[-1] - built.com_reference
    dcm_err = np.linalg.norm(log.dcm - built.com_reference, axis=1)
    limits = kernel.model.torque_limits
    metrics = {
        "command": "stand",
        "scenario": scenario.name,
        "robot": built.robot_config.name,
        "fell": fell,
        "fall_time_s": fall_time,
        "steps_completed": 0,
        "dcm_error_rms_m": float(np.sqrt(np.mean(dcm_err**2))),
        "dcm_error_max_m": float(np.max(dcm_err)),
        "com_error_end_m": float(np.linalg.norm(error)),
        "com_error_end_xyz_m": error.tolist(),
        **controller_metrics(built.controller, root_context, scenario.wbc.solver),
        "controller_rate_hz": 1.0 / scenario.controller_period,
        "torque_ratio_max": float(np.max(np.abs(log.actuation) / limits)) if log.t.size else 0,
        "push": {"force_n": scenario.push_force, "direction": scenario.push_direction,
                 "duration_s": scenario.push_duration, "start_s": scenario.push_time},
    }
    metrics.update(timing_metrics(float(log.t[-1]) if log.t.size else 0.0, wall))
    return metrics


def write_plots(out: Path, scenario: StandScenario, built: StandDiagram, log: StandLog) -> list:
    """CoM/DCM, contact forces per foot and torques against their limits (PNG)."""
    from loco_drake import plotting

    shade = [(scenario.push_time, scenario.push_time + scenario.push_duration, "push")] \
        if scenario.push_force > 0 else []
    paths = []
    for axis, name in enumerate("xyz"):
        paths.append(plotting.plot_signals(
            out / f"com_dcm_{name}.png", log.t,
            {f"CoM {name}": log.com[:, axis], f"DCM {name}": log.dcm[:, axis],
             f"{name}_ref": log.com_reference[:, axis]},
            f"{name} [m]", shade, title=f"CoM and DCM ({name})"))
    paths.append(plotting.plot_signals(
        out / "contact_forces.png", log.t,
        {"left foot F": log.foot_wrenches[:, 3:6], "right foot F": log.foot_wrenches[:, 9:12]},
        "force [N]", shade, title="QP contact forces per foot (world)"))
    paths.append(_plot_torques(out / "torques.png", log, built, shade))
    return paths


def _plot_torques(path: Path, log: StandLog, built: StandDiagram, shade) -> Path:
    from matplotlib.figure import Figure

    kernel = built.controller.kernel
    names, limits = kernel.model.joint_names, kernel.model.torque_limits
    fig = Figure(figsize=(10, 5), layout="constrained")
    ax = fig.subplots()
    for start, end, *_ in shade:
        ax.axvspan(start, end, color="tab:orange", alpha=0.15, linewidth=0)
    ratio = log.actuation / limits
    for j, name in enumerate(names):
        ax.plot(log.t, ratio[:, j], linewidth=1.0, label=name)
    for bound in (-1.0, 1.0):
        ax.axhline(bound, color="black", linestyle="--", linewidth=1.2)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("torque / limit [-]")
    ax.set_title("joint torques against their limits")
    ax.legend(loc="upper right", fontsize=6, ncol=3)
    ax.grid(True, alpha=0.3)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path


def run_stand(scenario: StandScenario, out_dir=None, html: bool = True,
              progress: bool = True) -> dict:
    """Simulate ``scenario`` and, with ``out_dir``, write ``metrics.json``, plots,
    ``replay.html`` (unless ``html=False``) and ``log.npz``.

    Returns:
        The metrics dict (CONTRACT keys plus the standing figures).
    """
    meshcat = replay_meshcat(html, out_dir)
    built, log, wall, simulator = simulate_stand(scenario, meshcat, progress)
    metrics = compute_metrics(scenario, built, log, wall, simulator.get_context())
    if out_dir is not None:
        write_run_outputs(out_dir, metrics, lambda out: write_plots(out, scenario, built, log),
                          log.arrays(), built.visualizer, meshcat)
    return metrics


def survives_push(scenario: StandScenario, force: float) -> bool:
    """True if ``scenario`` with ``push_force = force`` [N] ends standing without QP
    failures."""
    run = dataclasses.replace(scenario, push_force=float(force))
    metrics = run_stand(run, out_dir=None, html=False, progress=False)
    return not metrics["fell"] and metrics["qp"]["failures"] == 0


def largest_survived_push(direction: str, duration: float = 0.1, push_time: float = 1.0,
                          stand_time: float = 4.0, low: float = 0.0, high: float = 800.0,
                          tolerance: float = 5.0, base: StandScenario | None = None) -> dict:
    """Bisect the torso push force [N] the robot survives (no fall, no QP failure).

    Args:
        direction: ``"x"``, ``"y"``, ``"-x"`` or ``"-y"``.
        duration: [s] push length.
        push_time: [s] push start.
        stand_time: [s] simulated time of each trial.
        low, high: [N] initial bracket (``low`` must be survived; ``high`` is raised by
            doubling until a fall if it is survived).
        tolerance: [N] stop when ``high - low`` is below it.
        base: Scenario to modify (default :class:`StandScenario`).

    Returns:
        ``{"direction", "duration_s", "survived_n", "failed_n", "trials": [(force, ok)]}``.
    """
    from loco_drake.scenarios.stand import PUSH_DIRECTIONS

    check_choice("direction", direction, PUSH_DIRECTIONS)
    check_positive("tolerance", tolerance)
    scenario = dataclasses.replace(base or StandScenario(), push_direction=direction,
                                   push_duration=check_positive("duration", duration),
                                   push_time=push_time, duration=stand_time,
                                   name=f"push_{direction}")
    trials = []

    def trial(force):
        ok = survives_push(scenario, force)
        trials.append((float(force), ok))
        return ok

    while trial(high):
        low, high = high, 2.0 * high
    while high - low > tolerance:
        mid = 0.5 * (low + high)
        if trial(mid):
            low = mid
        else:
            high = mid
    return {"direction": direction, "duration_s": duration, "survived_n": low,
            "failed_n": high, "trials": trials}
