"""Small helpers for the Jupyter notebooks in ``notebooks/``: test mode and inline display.

The notebooks stay thin: they call the package's planners, controllers and experiments
and use these helpers only to pick shorter settings under test and to show results inline.

- :func:`in_test_mode` reads ``LOCO_DRAKE_NOTEBOOK_TEST`` (set by ``tests/test_notebooks.py``)
  and :func:`choose` picks a full or a shortened value from it.
- :func:`plot_per_axis` draws signals per axis x/y/z (desired black dashed, others coloured)
  on a ``matplotlib.figure.Figure``; :func:`show_figure` shows any figure inline as PNG, so
  nothing depends on pyplot's global state or on the matplotlib backend (``Agg`` under test).
- :func:`show_images`, :func:`show_svg` and :func:`show_diagram` show PNG files, SVG text and
  the rendered system diagrams of :mod:`loco_drake.experiments.diagrams`.

IPython is imported only when something is displayed, so the module imports without it.
"""

from __future__ import annotations

import io
import os
import shutil
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array

#: Environment variable that switches the notebooks to short runs (``1``, ``true``, ``yes``).
TEST_MODE_VARIABLE = "LOCO_DRAKE_NOTEBOOK_TEST"
_TRUE = {"1", "true", "yes", "on"}
_FALSE = {"", "0", "false", "no", "off"}

AXIS_NAMES = ("x", "y", "z")


def in_test_mode(environ: Mapping[str, str] | None = None) -> bool:
    """Whether ``LOCO_DRAKE_NOTEBOOK_TEST`` asks for the shortened test runs.

    Args:
        environ: the environment to read (default ``os.environ``).

    Raises:
        ConfigError: the variable holds something other than a yes/no word.
    """
    env = os.environ if environ is None else environ
    value = env.get(TEST_MODE_VARIABLE, "").strip().lower()
    if value in _TRUE:
        return True
    if value in _FALSE:
        return False
    raise ConfigError(f"{TEST_MODE_VARIABLE}={value!r} must be one of 1/0, true/false, yes/no")


def choose(full, test, environ: Mapping[str, str] | None = None):
    """``test`` in test mode (:func:`in_test_mode`), else ``full``."""
    return test if in_test_mode(environ) else full


def _is_desired(label: str) -> bool:
    return label.startswith(("desired", "reference")) or label.endswith(("_des", "_ref"))


def plot_per_axis(
    t,
    series: Mapping,
    ylabel: str = "position [m]",
    title: str = "",
    markers: Mapping | None = None,
    axes_names=AXIS_NAMES,
    figsize=(12, 3.2),
) -> Figure:
    """One subplot per axis with every series of shape (T, 3) drawn on each.

    Series whose label starts with ``"desired"``/``"reference"`` or ends with
    ``"_des"``/``"_ref"`` are drawn black dashed, the others in colour.

    Args:
        t: times [s], shape (T,).
        series: label → values (T, 3).
        ylabel: quantity and unit of the values, e.g. ``"position [m]"``.
        title: figure title.
        markers: label → ``(times (M,), points (M, 3))`` drawn as dots (e.g. waypoints).
        axes_names: names of the three columns.
        figsize: figure size [in].

    Returns:
        The figure (show it with :func:`show_figure`).
    """
    t = as_finite_array("t", t, (None,))
    if not series:
        raise ConfigError("series is empty; nothing to plot")
    fig = Figure(figsize=figsize, layout="constrained")
    axes = fig.subplots(1, 3, sharex=True)
    color = 0
    for label, values in series.items():
        v = as_finite_array(f"series {label!r}", values, (t.size, 3))
        style = (
            {"color": "black", "linestyle": "--", "linewidth": 1.2}
            if _is_desired(label)
            else {"color": f"C{color % 10}", "linewidth": 1.5}
        )
        color += 0 if _is_desired(label) else 1
        for k, ax in enumerate(axes):
            ax.plot(t, v[:, k], label=label, **style)
    for label, (times, points) in (markers or {}).items():
        times = as_finite_array(f"markers {label!r} times", times, (None,))
        points = as_finite_array(f"markers {label!r} points", points, (times.size, 3))
        for k, ax in enumerate(axes):
            ax.plot(times, points[:, k], "o", markersize=4, color="black", label=label)
    for k, ax in enumerate(axes):
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"{axes_names[k]}: {ylabel}")
        ax.grid(True, color="0.85", linewidth=0.6)
    axes[0].legend(loc="best", fontsize=8)
    if title:
        fig.suptitle(title)
    return fig


def figure_png(fig: Figure, dpi: int = 100) -> bytes:
    """PNG bytes of ``fig`` (rendered with the Agg canvas, whatever the backend)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()


def show_figure(fig: Figure, dpi: int = 100) -> None:
    """Display ``fig`` inline as a PNG image."""
    from IPython.display import Image, display

    display(Image(data=figure_png(fig, dpi)))


def show_images(paths: Iterable, width: int | None = 900) -> None:
    """Display PNG files inline, each under its file name.

    Raises:
        ConfigError: a file does not exist.
    """
    from IPython.display import Image, Markdown, display

    for path in map(Path, paths):
        if not path.is_file():
            raise ConfigError(f"image path={str(path)!r} does not exist")
        display(Markdown(f"`{path.name}`"))
        display(Image(filename=str(path), width=width))


def show_svg(svg: str) -> None:
    """Display SVG text inline."""
    from IPython.display import SVG, display

    display(SVG(data=svg))


def show_diagram(name: str) -> bool:
    """Render system diagram ``name`` (see :mod:`loco_drake.experiments.diagrams`) inline.

    Returns:
        True if it was shown; False (with a printed reason) if graphviz's ``dot`` is missing.
    """
    from loco_drake.experiments.diagrams import diagram_svg

    if shutil.which("dot") is None:
        print(
            f"diagram {name!r} skipped: graphviz's 'dot' is not installed "
            "(apt-get install graphviz)"
        )
        return False
    show_svg(diagram_svg(name))
    return True


def as_table(values: Mapping, keys: Iterable | None = None) -> str:
    """Markdown table of ``key | value`` rows (floats to 4 significant digits)."""
    rows = ["| key | value |", "| --- | --- |"]
    for key in values.keys() if keys is None else keys:
        value = values[key]
        if isinstance(value, (float, np.floating)):
            value = f"{float(value):.4g}"
        rows.append(f"| {key} | {value} |")
    return "\n".join(rows)


def show_table(values: Mapping, keys: Iterable | None = None) -> None:
    """Display :func:`as_table` of ``values`` inline."""
    from IPython.display import Markdown, display

    display(Markdown(as_table(values, keys)))
