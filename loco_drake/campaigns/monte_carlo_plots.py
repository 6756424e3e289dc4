"""Plots of a Monte-Carlo campaign (PNG, matplotlib ``Figure`` in the project's style):
histograms of the tracking errors over the completed cases with the survival count, and
every drawn parameter against the DCM error, survived cases as circles, the others as
crosses."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from loco_drake import plotting
from loco_drake.campaigns.monte_carlo import SUMMARISED
from loco_drake.campaigns.plots import FELL_STYLE, SURVIVED_STYLE


def write_random_plots(out: Path, summary: dict, rows: list[dict], columns) -> list[Path]:
    """Write ``monte_carlo_errors.png`` and (with drawn parameters)
    ``monte_carlo_parameters.png`` into ``out``; returns their paths."""
    out = Path(out)
    paths = [error_histograms(out / "monte_carlo_errors.png", summary, rows)]
    if columns:
        paths.append(parameter_scatter(out / "monte_carlo_parameters.png", rows, columns))
    return paths


def error_histograms(path, summary: dict, rows: list[dict]) -> Path:
    """One histogram per :data:`~.monte_carlo.SUMMARISED` metric (completed cases, survived
    and not stacked) and the outcome counts."""
    fig = Figure(figsize=(4.0 * (len(SUMMARISED) + 1), 3.6), layout="constrained")
    axes = fig.subplots(1, len(SUMMARISED) + 1, squeeze=False)[0]
    completed = [r for r in rows if r["completed"]]
    for ax, (key, label) in zip(axes, SUMMARISED.items()):
        groups = [[r[key] for r in completed if bool(r["survived"]) == ok
                   and r[key] is not None] for ok in (True, False)]
        values = groups[0] + groups[1]
        if values:
            bins = np.linspace(min(values), max(values) + 1e-12, 16)
            ax.hist(groups, bins=bins, stacked=True, color=["tab:green", "tab:red"],
                    label=["survived", "not survived"])
        ax.set_xlabel(label)
        ax.set_ylabel("cases")
        plotting.style_axes(ax)
    axes[0].legend(loc="best", fontsize=8)
    c = summary["counts"]
    labels = ["survived", "not survived", "errors"]
    axes[-1].bar(labels, [c["survived"], c["cases"] - c["survived"] - c["errors"],
                          c["errors"]], color=["tab:green", "tab:red", "0.5"])
    axes[-1].set_ylabel("cases")
    rate = summary.get("survival_rate")
    axes[-1].set_title("survival" + ("" if rate is None else f" {100 * rate:.1f} %"),
                       fontsize=10)
    plotting.style_axes(axes[-1])
    context = summary["context"]
    fig.suptitle(f"Monte-Carlo {context['experiment']} {context['scenario']}: "
                 f"{c['cases']} cases", fontsize=10)
    return plotting.save_figure(fig, path)


def parameter_scatter(path, rows: list[dict], columns) -> Path:
    """Every drawn parameter against the DCM error RMS of its case."""
    columns = list(columns)
    ncols = min(4, len(columns))
    nrows = -(-len(columns) // ncols)
    fig = Figure(figsize=(3.6 * ncols, 3.0 * nrows), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for ax, column in zip(axes, columns):
        for ok, style, label in ((True, SURVIVED_STYLE, "survived"),
                                 (False, FELL_STYLE, "not survived")):
            chosen = [r for r in rows if bool(r["survived"]) == ok
                      and r["dcm_error_rms_m"] is not None]
            if chosen:
                ax.scatter([r[column] for r in chosen],
                           [r["dcm_error_rms_m"] for r in chosen], label=label, **style)
        ax.set_xlabel(column, fontsize=8)
        ax.set_ylabel("DCM error RMS [m]", fontsize=8)
        plotting.style_axes(ax)
    for ax in axes[len(columns):]:
        ax.set_visible(False)
    axes[0].legend(loc="best", fontsize=7)
    return plotting.save_figure(fig, path)
