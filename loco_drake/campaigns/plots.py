"""Plots of a push campaign: a polar push-recovery map per phase and the survival rate
against the push force (PNG, matplotlib ``Figure`` in the project's style).

The maps are top views with the robot facing up (+x, 0°) and +y (90°) to its left; the
radius is the push force [N]. Survived cases are circles, the others crosses (a case
recorded with an error is a grey triangle); the closed line joins the boundary of every
direction (the largest force survived, 0 when none was).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from loco_drake import plotting

SURVIVED_STYLE = {"marker": "o", "facecolors": "none", "edgecolors": "tab:green", "s": 36}
FELL_STYLE = {"marker": "x", "color": "tab:red", "s": 36}
ERROR_STYLE = {"marker": "^", "color": "0.5", "s": 36}
BOUNDARY_STYLE = {"color": "tab:blue", "linewidth": 1.5}


def write_campaign_plots(out: Path, summary: dict, rows: list[dict]) -> list[Path]:
    """Write ``push_map_phase<i>.png`` (one per phase, one polar axes per push duration)
    and ``survival_rate.png`` into ``out``; returns their paths."""
    out = Path(out)
    phases = sorted({b["phase"] for b in summary["boundaries"]})
    paths = [push_map(out / f"push_map_phase{i}.png", summary, rows, phase)
             for i, phase in enumerate(phases)]
    if summary["boundaries"]:
        paths.append(survival_rate(out / "survival_rate.png", summary, rows))
    return paths


def push_map(path, summary: dict, rows: list[dict], phase: float) -> Path:
    """The polar map of ``phase``: every case and the boundary, per push duration."""
    durations = sorted({b["push_duration_s"] for b in summary["boundaries"]
                        if b["phase"] == phase})
    fig = Figure(figsize=(4.6 * len(durations), 5.0), layout="constrained")
    axes = fig.subplots(1, len(durations), subplot_kw={"projection": "polar"},
                        squeeze=False)[0]
    for ax, duration in zip(axes, durations):
        cases = [r for r in rows if r["phase"] == phase and r["push_duration_s"] == duration]
        bounds = [b for b in summary["boundaries"]
                  if b["phase"] == phase and b["push_duration_s"] == duration]
        _draw_cases(ax, cases)
        _draw_boundary(ax, bounds)
        ax.set_theta_zero_location("N")
        ax.grid(True, color="0.85", linewidth=0.6)
        ax.set_title(f"push {duration:g} s", fontsize=10)
    axes[0].legend(loc="lower left", bbox_to_anchor=(-0.15, -0.15), fontsize=8)
    fig.suptitle(f"push recovery, {_onset_text(summary, phase)}\nradius: force [N]; "
                 "0° = +x (forward), 90° = +y (left)", fontsize=10)
    return plotting.save_figure(fig, path)


def _draw_cases(ax, cases: list[dict]) -> None:
    groups = [("survived", SURVIVED_STYLE, lambda r: r["survived"]),
              ("not survived", FELL_STYLE, lambda r: not r["survived"] and not r["error"]),
              ("error", ERROR_STYLE, lambda r: bool(r["error"]))]
    for label, style, member in groups:
        chosen = [r for r in cases if member(r)]
        if chosen:
            ax.scatter([math.radians(r["angle_deg"]) for r in chosen],
                       [r["force_n"] for r in chosen], label=label, **style)


def _draw_boundary(ax, bounds: list[dict]) -> None:
    if not bounds:
        return
    bounds = sorted(bounds, key=lambda b: b["angle_deg"] % 360.0)
    theta = [math.radians(b["angle_deg"]) for b in bounds]
    radius = [b["survived_n"] or 0.0 for b in bounds]
    ax.plot(theta + theta[:1], radius + radius[:1], label="boundary", **BOUNDARY_STYLE)


def _onset_text(summary: dict, phase: float) -> str:
    if summary["context"]["experiment"] == "walk":
        return f"onset at {phase:g} of the step"
    return f"onset {phase:g} s"


def survival_rate(path, summary: dict, rows: list[dict]) -> Path:
    """Share of the directions surviving each force [-], one line per (phase, duration):
    measured at the magnitudes of a grid; from the boundaries of a bisection (a direction
    survives every force up to its boundary)."""
    fig = Figure(figsize=(7, 4.2), layout="constrained")
    ax = fig.subplots()
    keys = sorted({(b["phase"], b["push_duration_s"]) for b in summary["boundaries"]})
    for phase, duration in keys:
        label = f"{_onset_text(summary, phase)}, push {duration:g} s"
        if summary["mode"] == "grid":
            forces, rate = _measured_rate(rows, phase, duration)
            ax.plot(forces, rate, marker="o", linewidth=1.5, label=label)
        else:
            forces, rate = _boundary_rate(summary["boundaries"], phase, duration)
            ax.step(forces, rate, where="post", linewidth=1.5, label=label)
    ax.set_xlabel("push force [N]")
    ax.set_ylabel("survival rate [-]")
    ax.set_ylim(-0.03, 1.05)
    ax.legend(loc="best", fontsize=8)
    plotting.style_axes(ax)
    ax.set_title("survival rate over the push directions")
    return plotting.save_figure(fig, path)


def _measured_rate(rows, phase, duration):
    chosen = [r for r in rows if r["phase"] == phase and r["push_duration_s"] == duration]
    forces = sorted({r["force_n"] for r in chosen})
    rate = [np.mean([bool(r["survived"]) for r in chosen if r["force_n"] == f])
            for f in forces]
    return forces, rate


def _boundary_rate(boundaries, phase, duration):
    """Forces [N] and the share of directions whose boundary lies above each: the
    value of a post-step on ``[force_i, force_i+1)``."""
    chosen = [b["survived_n"] or 0.0 for b in boundaries
              if b["phase"] == phase and b["push_duration_s"] == duration]
    top = max([b["failed_n"] or 0.0 for b in boundaries] + chosen + [1.0])
    forces = np.concatenate(([0.0], np.sort(chosen), [top]))
    return forces, [float(np.mean([c > f for c in chosen])) for f in forces]


def compare_push_maps(path, campaigns: dict, title: str = "push recovery") -> Path:
    """Write :func:`push_map_comparison` of ``campaigns`` to ``path`` (PNG)."""
    return plotting.save_figure(push_map_comparison(campaigns, title), path)


def push_map_comparison(campaigns: dict, title: str = "push recovery") -> Figure:
    """One polar axes per onset phase with the boundary of every campaign in
    ``campaigns`` (label → its ``summary.json`` content), for one push duration each: e.g.
    a walking map beside its expect-fall twin."""
    phases = sorted({b["phase"] for s in campaigns.values() for b in s["boundaries"]})
    fig = Figure(figsize=(4.4 * len(phases), 4.9), layout="constrained")
    axes = fig.subplots(1, len(phases), subplot_kw={"projection": "polar"},
                        squeeze=False)[0]
    colors = ("tab:blue", "tab:red", "tab:green", "tab:purple")
    for ax, phase in zip(axes, phases):
        for (label, summary), color in zip(campaigns.items(), colors):
            bounds = sorted((b for b in summary["boundaries"] if b["phase"] == phase),
                            key=lambda b: b["angle_deg"] % 360.0)
            if not bounds:
                continue
            theta = [math.radians(b["angle_deg"]) for b in bounds]
            radius = [b["survived_n"] or 0.0 for b in bounds]
            ax.plot(theta + theta[:1], radius + radius[:1], color=color, linewidth=1.6,
                    marker="o", markersize=3.5, label=label)
            ax.fill(theta + theta[:1], radius + radius[:1], color=color, alpha=0.08)
        ax.set_theta_zero_location("N")
        ax.grid(True, color="0.85", linewidth=0.6)
        first = next(iter(campaigns.values()))
        ax.set_title(_onset_text(first, phase), fontsize=10)
    axes[0].legend(loc="lower left", bbox_to_anchor=(-0.2, -0.18), fontsize=8)
    fig.suptitle(f"{title}\nradius: strongest survived push [N]; 0° = +x (forward), "
                 "90° = +y (left)", fontsize=10)
    return fig
