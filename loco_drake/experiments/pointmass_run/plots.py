"""The point-mass running experiment's plots in the style of Figs. 6.7 and 6.10–6.12.

Object-oriented matplotlib only (``matplotlib.figure.Figure``), the colours and styling of
:mod:`loco_drake.plotting`: desired signals black dashed, actual coloured, forces shaded.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from loco_drake import plotting
from loco_drake.experiments.pointmass_run.metrics import intersection_deviation

_SEGMENT_COLORS = ("tab:blue", "tab:red", "tab:green")


def write_plots(out: Path, scenario, built, log) -> list[Path]:
    """All plots that apply to the run's scenario; returns the written paths."""
    s, records = scenario, log.records
    feet = np.array([r.foothold for r in records]).reshape(-1, 3)
    targets = np.array([r.target for r in records]).reshape(-1, 3)
    paths = [
        plotting.plot_pointmass_3d(
            out / "run_3d.png",
            built.terrain,
            log.com,
            footholds_planned=targets,
            footholds_adjusted=feet,
            title=f"point-mass running: {s.name}",
        )
    ]
    paths.append(plot_foot_tracking(out / "foot_tracking.png", s, log))
    if s.course == "joystick" and len(log.t) > 1:
        paths.append(plot_phase(out / "phase_plots.png", s, log))
    if not s.project_to_leg:
        paths.append(plot_intersection_deviation(out / "force_intersection.png", s, log))
    if s.crossover_clearance is not None or s.yaw_rate_points:
        paths.append(plot_top_view(out / "top_view.png", s, log))
    return paths


def _shade(ax, scenario) -> None:
    for f in scenario.force_intervals():
        ax.axvspan(f.start, min(f.end, scenario.duration), **plotting.SHADE_STYLE)


def _joystick_error(scenario, log):
    pos, vel, _ = scenario.make_reference().pose(log.t)
    return (
        np.column_stack([log.com[:, :2] - pos, log.com[:, 2]]),
        np.column_stack([log.com_velocity[:, :2] - vel, log.com_velocity[:, 2]]),
    )


def plot_phase(path, s, log) -> Path:
    """Fig. 6.10: phase plots ``(Δx, Δẋ)``, ``(Δy, Δẏ)``, ``(z, ż)`` of the CoM error to the
    joystick reference; before (blue), during (red) and after (green) the force; the star
    is the initial state."""
    e, ed = _joystick_error(s, log)
    forces = s.force_intervals()
    first = min((f.start for f in forces), default=np.inf)
    last = max((f.end for f in forces), default=np.inf)
    segments = [log.t < first, (log.t >= first) & (log.t < last), log.t >= last]
    labels = ("before the force", "during the force", "after the force")
    names = ("Δx [m]", "Δy [m]", "z [m]")
    rates = ("Δẋ [m/s]", "Δẏ [m/s]", "ż [m/s]")
    fig = Figure(figsize=(13, 4.2), layout="constrained")
    axes = fig.subplots(1, 3)
    for k, ax in enumerate(axes):
        for sel, color, label in zip(segments, _SEGMENT_COLORS, labels):
            if np.any(sel):
                ax.plot(e[sel, k], ed[sel, k], color=color, linewidth=0.8, label=label)
        ax.plot(
            e[0, k],
            ed[0, k],
            marker="*",
            color="black",
            markersize=12,
            linestyle="none",
            label="initial state",
        )
        ax.set_xlabel(names[k])
        ax.set_ylabel(rates[k])
        plotting.style_axes(ax)
    axes[0].legend(loc="best", fontsize=8)
    fig.suptitle(f"CoM error to the joystick reference: {s.name}")
    return plotting.save_figure(fig, path)


def plot_foot_tracking(path, s, log) -> Path:
    """Fig. 6.11: left, CoM (lines) and stance-foot positions (thick bars, only in stance)
    per axis; right, executed minus target foothold per step and axis."""
    records = log.records
    fig = Figure(figsize=(13, 7.5), layout="constrained")
    axes = fig.subplots(3, 2, sharex="col")
    stance = np.where(
        log.contact[:, :1] > 0.5,
        log.feet[:, :3],
        np.where(log.contact[:, 1:] > 0.5, log.feet[:, 3:], np.nan),
    )
    times = np.array([r.time for r in records])
    errors = np.array([r.foothold - r.target for r in records]).reshape(-1, 3)
    for k in range(3):
        ax = axes[k, 0]
        _shade(ax, s)
        ax.plot(log.t, log.com[:, k], color=plotting.AXIS_COLORS[k], linewidth=1.4, label="CoM")
        ax.plot(log.t, stance[:, k], color="black", linewidth=3.0, label="stance foot")
        ax.set_ylabel(f"{plotting.AXIS_NAMES[k]} [m]")
        plotting.style_axes(ax)
        ax = axes[k, 1]
        _shade(ax, s)
        ax.axhline(0.0, **plotting.DESIRED_STYLE)
        if times.size > 1:
            ax.plot(
                times[1:],
                100.0 * errors[1:, k],
                marker="o",
                markersize=3,
                color=plotting.AXIS_COLORS[k],
            )
        ax.set_ylabel(f"foot - target {plotting.AXIS_NAMES[k]} [cm]")
        plotting.style_axes(ax)
    axes[0, 0].legend(loc="best", fontsize=8)
    axes[2, 0].set_xlabel("time [s]")
    axes[2, 1].set_xlabel("touch-down time [s]")
    fig.suptitle(f"foot positions and target errors: {s.name}")
    return plotting.save_figure(fig, path)


def plot_intersection_deviation(path, s, log) -> Path:
    """Fig. 6.12: deviation of the force-line/floor intersection from the stance foot over
    the stance phases, pieced together along the time axis."""
    t, dev, k = intersection_deviation(s, log)
    fig = Figure(figsize=(10, 5), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    stance_time = np.zeros_like(t)
    for i, number in enumerate(np.unique(k)):
        sel = k == number
        stance_time[sel] = i * s.stance_time + (t[sel] - t[sel][0])
    for axis, ax in enumerate(axes):
        for number in np.unique(k):
            sel = k == number
            ax.plot(
                stance_time[sel],
                1000.0 * dev[sel, axis],
                color=plotting.AXIS_COLORS[axis],
                linewidth=1.2,
            )
        ax.set_ylabel(f"x_int - x_foot, {plotting.AXIS_NAMES[axis]} [mm]")
        plotting.style_axes(ax)
    axes[1].set_xlabel("stance time, stances pieced together [s]")
    fig.suptitle("force-line intersection deviation (commanded, unprojected force)")
    return plotting.save_figure(fig, path)


def plot_top_view(path, s, log) -> Path:
    """Fig. 6.7: top view of the CoM path, the joystick path, the targets and the executed
    footholds (left foot orange, right foot blue)."""
    records = log.records
    ref, _, _ = s.make_reference().pose(log.t)
    fig = Figure(figsize=(8, 7), layout="constrained")
    ax = fig.subplots()
    ax.plot(ref[:, 0], ref[:, 1], **plotting.DESIRED_STYLE, label="joystick path")
    ax.plot(log.com[:, 0], log.com[:, 1], color="tab:green", linewidth=1.5, label="CoM")
    for side, color, name in ((1, "tab:orange", "left"), (-1, "tab:blue", "right")):
        feet = np.array([r.foothold for r in records if r.side == side]).reshape(-1, 3)
        goal = np.array([r.target for r in records if r.side == side]).reshape(-1, 3)
        ax.plot(feet[:, 0], feet[:, 1], "o", color=color, label=f"{name} foot")
        ax.plot(goal[:, 0], goal[:, 1], "x", color="black", markersize=5)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="best", fontsize=8)
    plotting.style_axes(ax)
    return plotting.save_figure(fig, path)
