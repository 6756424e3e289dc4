"""The whole-body running experiment's plots in the style of the thesis (Figs. 6.2/6.17,
6.14, 6.15)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from loco_drake.plotting import (
    AXIS_COLORS,
    AXIS_NAMES,
    DESIRED_STYLE,
    _shade,
    plot_task_residuals,
    save_figure,
    style_axes,
)


def _reanchored(log) -> bool:
    """True if the reference the targets follow departs from the time-anchored joystick."""
    return bool(np.any(np.abs(log.reference[:, :2] - log.joystick[:, :2]) > 1e-9))


def plot_com_path(path, log, title: str = "") -> Path:
    """Fig. 6.14: CoM path (top view) and x, y, speed against the joystick reference (and,
    if it was re-anchored to the measured CoM, the time-anchored joystick, grey)."""
    fig = Figure(figsize=(10, 7))
    top = fig.add_subplot(2, 1, 1)
    if _reanchored(log):
        top.plot(log.joystick[:, 0], log.joystick[:, 1], color="0.6", linewidth=0.8,
                 label="joystick (time-anchored)")
    top.plot(log.reference[:, 0], log.reference[:, 1], **DESIRED_STYLE, label="joystick")
    top.plot(log.com[:, 0], log.com[:, 1], color="tab:blue", label="CoM")
    for k, name in enumerate(("left", "right")):
        down = log.soles[:, k, 2] < 0.01
        top.plot(log.soles[down, k, 0], log.soles[down, k, 1], ".", ms=2,
                 color=("tab:green", "tab:red")[k], label=f"{name} sole (ground)")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.set_aspect("equal", adjustable="datalim")
    top.legend(loc="best", fontsize=8)
    style_axes(top)
    ax = fig.add_subplot(2, 2, 3)
    for j in range(2):
        ax.plot(log.t, log.reference[:, j], **DESIRED_STYLE)
        ax.plot(log.t, log.com[:, j], color=AXIS_COLORS[j], label=AXIS_NAMES[j])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position [m]")
    ax.legend(loc="best", fontsize=8)
    style_axes(ax)
    ax = fig.add_subplot(2, 2, 4)
    ax.plot(log.t, np.hypot(log.reference[:, 2], log.reference[:, 3]), **DESIRED_STYLE,
            label="joystick")
    ax.plot(log.t, np.hypot(log.com_velocity[:, 0], log.com_velocity[:, 1]),
            color="tab:blue", label="CoM")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("horizontal speed [m/s]")
    ax.legend(loc="best", fontsize=8)
    style_axes(ax)
    fig.suptitle(title or "CoM path against the joystick reference")
    fig.tight_layout()
    return save_figure(fig, path)


def plot_com_error(path, log, shaded=(), title: str = "") -> Path:
    """Fig. 6.15: CoM minus joystick reference (x, y) and the CoM height, pushes shaded;
    with a re-anchored reference also the error against the time-anchored joystick
    (grey)."""
    fig = Figure(figsize=(9, 6))
    err = log.com[:, :2] - log.reference[:, :2]
    both = _reanchored(log)
    for j in range(3):
        ax = fig.add_subplot(3, 1, j + 1)
        _shade(ax, shaded)
        if j < 2:
            if both:
                ax.plot(log.t, log.com[:, j] - log.joystick[:, j], color="0.6",
                        linewidth=0.8, label="against the time-anchored joystick")
            ax.plot(log.t, err[:, j], color=AXIS_COLORS[j], label="against the reference")
            ax.set_ylabel(f"{AXIS_NAMES[j]} error [m]")
            if both:
                ax.legend(loc="best", fontsize=7)
        else:
            ax.plot(log.t, log.com[:, 2], color=AXIS_COLORS[2])
            ax.set_ylabel("CoM z [m]")
        style_axes(ax)
    ax.set_xlabel("t [s]")
    fig.suptitle(title or "CoM error against the joystick reference")
    fig.tight_layout()
    return save_figure(fig, path)


def plot_stance_forces(path, log, records, title: str = "") -> Path:
    """Figs. 6.2/6.17: ground reaction force per stance (QP forces of the stance foot,
    coloured) against the BID desired force (black dashed), over the time since touch-down."""
    fig = Figure(figsize=(10, 6))
    axes = [fig.add_subplot(1, 3, j + 1) for j in range(3)]
    times = [r.time for r in records] + [float(log.t[-1])]
    for i, r in enumerate(records):
        sel = (log.t >= r.time) & (log.t < times[i + 1]) & (log.phase > 0.5)
        if np.count_nonzero(sel) < 3:
            continue
        k = 0 if r.side > 0 else 1
        tau = log.t[sel] - r.time
        force = log.foot_wrenches[sel, 6 * k + 3:6 * k + 6]
        for j in range(3):
            axes[j].plot(tau, force[:, j], color=AXIS_COLORS[j], alpha=0.35, linewidth=0.8)
            axes[j].plot(tau, log.com_force_desired[sel, j], **{**DESIRED_STYLE,
                                                                "linewidth": 0.6})
    for j, ax in enumerate(axes):
        ax.set_xlabel("time since touch-down [s]")
        ax.set_ylabel(f"F_{AXIS_NAMES[j]} [N]")
        style_axes(ax)
    fig.suptitle(title or "stance forces: QP (colour) vs BID desired (dashed)")
    fig.tight_layout()
    return save_figure(fig, path)


def write_plots(out: Path, scenario, log) -> list:
    """All running plots of a run into ``out`` (stance forces per ``log.records``);
    returns their paths."""
    shaded = [(r[0], r[1], "push" if i == 0 else None) for i, r in enumerate(scenario.forces)]
    running = np.flatnonzero(log.mode == 1)
    if scenario.walk_run_walk.walk_steps and running.size:  # walk → run → walk: the run shaded
        shaded.append((float(log.t[running[0]]), float(log.t[running[-1]]), "run"))
    return [
        plot_com_path(out / "com_path.png", log, f"whole-body running: {scenario.name}"),
        plot_com_error(out / "com_error.png", log, shaded,
                       f"CoM error ({scenario.name})"),
        plot_stance_forces(out / "stance_forces.png", log, log.records,
                           f"ground reaction forces per stance ({scenario.name})"),
        plot_task_residuals(out / "qp_task_residuals.png", log.t, log.qp_task_residuals,
                            log.contact_state, shaded,
                            f"how far the QP missed each task ({scenario.name})"),
    ]
