"""Plots in the style of the thesis figures: one subplot per axis x/y/z, desired signals black
dashed, actual signals coloured solid, perturbation intervals shaded, units on every axis.

Only the object-oriented matplotlib API is used (``matplotlib.figure.Figure``), so nothing
depends on pyplot's global state or an interactive backend.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array

AXIS_NAMES = ("x", "y", "z")
AXIS_COLORS = ("tab:blue", "tab:green", "tab:red")
DESIRED_STYLE = {"color": "black", "linestyle": "--", "linewidth": 1.2}
SHADE_STYLE = {"color": "tab:orange", "alpha": 0.15, "linewidth": 0}
DPI = 120


def plot_dcm_ecmp_tracking(path, t, xi_des, xi, ecmp_des, ecmp, shaded_intervals=(),
                           title: str = "") -> Path:
    """DCM and eCMP tracking per axis (Fig. 5.11 style): top row DCM, bottom row eCMP.

    Args:
        path: PNG file to write.
        t: times [s], shape (T,).
        xi_des, xi: desired and actual DCM [m], shape (T, 3).
        ecmp_des, ecmp: desired (e.g. point-foot position) and actual eCMP [m], shape (T, 3).
        shaded_intervals: perturbation intervals ``(t_start, t_end)`` or
            ``(t_start, t_end, label)`` [s] to shade.
        title: figure title.

    Returns:
        The written path.
    """
    t = as_finite_array("t", t, (None,))
    rows = [("DCM", xi_des, xi), ("eCMP", ecmp_des, ecmp)]
    fig = Figure(figsize=(12, 6.5), layout="constrained")
    axes = fig.subplots(2, 3, sharex=True)
    for r, (name, des, act) in enumerate(rows):
        des, act = _series(f"{name} desired", des, t), _series(name, act, t)
        for k in range(3):
            ax = axes[r, k]
            _shade(ax, shaded_intervals)
            ax.plot(t, act[:, k], color=AXIS_COLORS[k], linewidth=1.5, label="actual")
            ax.plot(t, des[:, k], **DESIRED_STYLE, label="desired")
            ax.set_ylabel(f"{name} {AXIS_NAMES[k]} [m]")
            style_axes(ax)
            if r == 1:
                ax.set_xlabel("time [s]")
    axes[0, 0].legend(loc="best", fontsize=8)
    if title:
        fig.suptitle(title)
    return save_figure(fig, path)


def plot_signals(path, t, series: dict, ylabel: str, shaded_intervals=(),
                 title: str = "", xlabel: str = "time [s]") -> Path:
    """Generic time plot: one line per series (one per column of a 2-D series).

    Series whose label starts with ``"desired"`` or ends with ``"_des"``/``"_ref"`` are drawn
    black dashed; the others coloured solid.

    Args:
        path: PNG file to write.
        t: times [s], shape (T,).
        series: label -> values, shape (T,) or (T, k); columns get suffixes ``x, y, z`` (k = 3)
            or ``[i]``.
        ylabel: y-axis label with unit, e.g. ``"force [N]"``.
        shaded_intervals: intervals ``(t_start, t_end[, label])`` [s] to shade.
        title: axes title.
        xlabel: x-axis label.
    """
    t = as_finite_array("t", t, (None,))
    if not series:
        raise ConfigError("series is empty; nothing to plot")
    fig = Figure(figsize=(9, 4), layout="constrained")
    ax = fig.subplots()
    _shade(ax, shaded_intervals)
    color_index = 0
    for label, values in series.items():
        v = np.asarray(values, dtype=float)
        v = v.reshape(-1, 1) if v.ndim == 1 else v
        if v.ndim != 2 or v.shape[0] != t.size:
            raise ConfigError(f"series {label!r} has shape {np.shape(values)}, expected "
                              f"({t.size},) or ({t.size}, k)")
        desired = label.startswith("desired") or label.endswith(("_des", "_ref"))
        for j in range(v.shape[1]):
            name = label if v.shape[1] == 1 else f"{label} {_column(j, v.shape[1])}"
            if desired:
                ax.plot(t, v[:, j], **DESIRED_STYLE, label=name)
            else:
                ax.plot(t, v[:, j], color=f"C{color_index % 10}", linewidth=1.5, label=name)
                color_index += 1
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(loc="best", fontsize=8)
    style_axes(ax)
    if title:
        ax.set_title(title)
    return save_figure(fig, path)


def plot_pointmass_3d(path, terrain, com, dcm=None, footholds_planned=None,
                      footholds_adjusted=None, title: str = "", resolution: float = 0.1) -> Path:
    """3-D view of a point-mass run over its terrain (Figs. 5.9/5.10 style).

    Args:
        path: PNG file to write.
        terrain: a :class:`~loco_drake.world.terrain.Terrain`.
        com: CoM trajectory [m], shape (T, 3).
        dcm: DCM trajectory [m], shape (T, 3), or None.
        footholds_planned: preplanned footholds [m], shape (K, 3), or None (black points).
        footholds_adjusted: adjusted footholds [m], shape (K', 3), or None (red crosses).
        title: axes title.
        resolution: terrain grid spacing [m].
    """
    com = as_finite_array("com", com, (None, 3))
    clouds = [com] + [as_finite_array(n, a, (None, 3)) for n, a in
                      (("dcm", dcm), ("footholds_planned", footholds_planned),
                       ("footholds_adjusted", footholds_adjusted)) if a is not None]
    pts = np.vstack(clouds)
    lo, hi = pts[:, :2].min(axis=0) - 0.5, pts[:, :2].max(axis=0) + 0.5
    widen = np.maximum(0.0, 2.0 - (hi - lo)) / 2.0  # at least 2 m wide in x and y
    lo, hi = lo - widen, hi + widen
    X, Y, Z = terrain.grid((lo[0], hi[0]), (lo[1], hi[1]), resolution)
    fig = Figure(figsize=(10, 6), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    ax.plot_surface(X, Y, Z, cmap="copper", alpha=0.5, linewidth=0, antialiased=True,
                    rstride=1, cstride=1)
    ax.plot(com[:, 0], com[:, 1], com[:, 2], color="tab:green", linewidth=2, label="CoM")
    if dcm is not None:
        d = clouds[1]
        ax.plot(d[:, 0], d[:, 1], d[:, 2], color="tab:blue", linewidth=1.2, label="DCM")
    if footholds_planned is not None:
        f = np.asarray(footholds_planned, float)
        ax.scatter(f[:, 0], f[:, 1], f[:, 2], color="black", s=18, depthshade=False,
                   label="planned footholds")
    if footholds_adjusted is not None:
        f = np.asarray(footholds_adjusted, float)
        ax.scatter(f[:, 0], f[:, 1], f[:, 2], color="tab:red", marker="x", s=30,
                   depthshade=False, label="adjusted footholds")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    span = np.ptp(np.vstack([pts, np.c_[X.ravel(), Y.ravel(), Z.ravel()]]), axis=0)
    ax.set_box_aspect(np.maximum(span, 0.3), zoom=1.25)
    ax.view_init(elev=25, azim=-60)
    ax.legend(loc="upper left", fontsize=8)
    if title:
        ax.set_title(title)
    return save_figure(fig, path)


def _series(name: str, values, t: np.ndarray) -> np.ndarray:
    return as_finite_array(name, values, (t.size, 3))


def _column(j: int, n: int) -> str:
    return AXIS_NAMES[j] if n == 3 else f"[{j}]"


def _shade(ax, intervals) -> None:
    for k, interval in enumerate(intervals):
        if len(interval) not in (2, 3):
            raise ConfigError(f"shaded interval {interval!r} must be (t0, t1) or (t0, t1, label)")
        label = interval[2] if len(interval) == 3 else None
        ax.axvspan(float(interval[0]), float(interval[1]), **SHADE_STYLE, label=label)


def style_axes(ax) -> None:
    """The thesis-style axes: light grid, no top and right spines."""
    ax.grid(True, color="0.85", linewidth=0.6)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)


def save_figure(fig: Figure, path) -> Path:
    """Write ``fig`` as PNG to ``path`` (parents created); return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    return path


def plot_torque_ratios(path, t, actuation, torque_limits, joint_names, shaded_intervals=(),
                       title: str = "joint torques against their limits") -> Path:
    """Each joint's torque over its limit [-] against time, the limits ±1 dashed."""
    fig = Figure(figsize=(10, 5), layout="constrained")
    ax = fig.subplots()
    for start, end, *_ in shaded_intervals:
        ax.axvspan(start, end, color="tab:orange", alpha=0.15, linewidth=0)
    ratio = np.asarray(actuation) / np.asarray(torque_limits)
    for j, name in enumerate(joint_names):
        ax.plot(t, ratio[:, j], linewidth=1.0, label=name)
    for bound in (-1.0, 1.0):
        ax.axhline(bound, color="black", linestyle="--", linewidth=1.2)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("torque / limit [-]")
    ax.set_title(title)
    ax.legend(loc="upper right", fontsize=6, ncol=3)
    ax.grid(True, alpha=0.3)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path


def plot_task_residuals(path, t, residuals, contact, shaded_intervals=(),
                        title: str = "how far the QP missed each task") -> Path:
    """The whole-body QP's task residuals against time (the log's ``qp_task_residuals``,
    :data:`~loco_drake.wbc.controller.TASK_RESIDUALS`): CoM torque [N m] and force [N]
    with a foot on the ground, each sole's linear acceleration [m/s²] (solid in stance,
    dotted in swing), and the torso [rad/s²] and posture RMS [rad/s²]; failed QPs are
    gaps.  Shaded intervals as in :func:`plot_signals`."""
    t = as_finite_array("t", t, (None,))
    r = np.array(residuals, dtype=float)
    if r.shape != (t.size, 6):
        raise ConfigError(f"residuals has shape {r.shape}, expected ({t.size}, 6)")
    c = np.asarray(contact, dtype=float)
    if c.shape != (t.size, 2):
        raise ConfigError(f"contact has shape {c.shape}, expected ({t.size}, 2)")
    r[r < 0.0] = np.nan  # failed QPs: nothing was measured
    on = c > 0.5
    fig = Figure(figsize=(9, 7))
    axes = [fig.add_subplot(3, 1, j + 1) for j in range(3)]
    supported = on.any(axis=1)
    ax = axes[0]
    ax.plot(t, np.where(supported, r[:, 1], np.nan), color="tab:blue", label="CoM force [N]")
    ax.plot(t, np.where(supported, r[:, 0], np.nan), color="tab:purple",
            label="CoM torque [N m]")
    ax.set_ylabel("CoM wrench miss")
    ax = axes[1]
    for k, (name, color) in enumerate((("left", "tab:green"), ("right", "tab:red"))):
        ax.plot(t, np.where(on[:, k], r[:, 2 + k], np.nan), color=color,
                label=f"{name} sole, stance")
        ax.plot(t, np.where(on[:, k], np.nan, r[:, 2 + k]), color=color, linestyle=":",
                label=f"{name} sole, swing")
    ax.set_ylabel("sole acc. miss [m/s²]")
    ax = axes[2]
    ax.plot(t, r[:, 4], color="tab:orange", label="torso")
    ax.plot(t, r[:, 5], color="0.4", label="posture (RMS)")
    ax.set_ylabel("miss [rad/s²]")
    for ax in axes:
        _shade(ax, shaded_intervals)
        ax.legend(loc="upper left", fontsize=7, ncol=2)
        style_axes(ax)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return save_figure(fig, path)
