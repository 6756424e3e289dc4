"""The notebooks in ``notebooks/``: committed clean, and executing top to bottom in test mode.

Execution needs ``nbclient``, ``nbformat`` and ``ipykernel`` (the ``notebooks``/``dev``
extras); without them those tests are skipped with the reason.  The lint test reads the
notebooks as plain JSON and always runs.
"""

from __future__ import annotations

import importlib.util
import json
import os
import time
from pathlib import Path

import pytest

from loco_drake.errors import ConfigError
from loco_drake.notebook_utils import TEST_MODE_VARIABLE, as_table, choose, in_test_mode

NOTEBOOK_DIR = Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))
#: Per-cell execution limit [s]; the whole notebook should take well under a minute.
CELL_TIMEOUT_S = 300
MISSING = [m for m in ("nbclient", "nbformat", "ipykernel") if importlib.util.find_spec(m) is None]


def _ids(paths):
    return [p.name for p in paths]


def test_notebooks_exist():
    """The notebook directory holds at least the DCM planning notebook."""
    assert "01_dcm_planning.ipynb" in _ids(NOTEBOOKS)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_notebook_committed_without_outputs(path):
    """Every code cell of a committed notebook has no outputs and no execution count, and the
    notebook names the ``python3`` kernel."""
    nb = json.loads(path.read_text(encoding="utf-8"))
    dirty = [
        i
        for i, cell in enumerate(nb["cells"])
        if cell["cell_type"] == "code" and (cell.get("outputs") or cell.get("execution_count"))
    ]
    assert not dirty, f"{path.name}: cells {dirty} have outputs or execution counts; clear them"
    assert nb["metadata"].get("kernelspec", {}).get("name") == "python3"


@pytest.mark.skipif(bool(MISSING), reason=f"notebook execution needs {', '.join(MISSING)}")
@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_notebook_executes(path, tmp_path):
    """The notebook runs top to bottom in test mode without an error (kernel ``python3``,
    ``LOCO_DRAKE_NOTEBOOK_TEST=1``, ``MPLBACKEND=Agg``, working directory a temporary one so
    its outputs land there)."""
    import nbformat
    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError

    nb = nbformat.read(path, as_version=4)
    env = dict(os.environ, **{TEST_MODE_VARIABLE: "1", "MPLBACKEND": "Agg"})
    client = NotebookClient(
        nb,
        kernel_name="python3",
        timeout=CELL_TIMEOUT_S,
        resources={"metadata": {"path": str(tmp_path)}},
    )
    start = time.perf_counter()
    try:
        client.execute(env=env)
    except CellExecutionError as error:
        pytest.fail(f"{path.name} failed:\n{error}")
    elapsed = time.perf_counter() - start
    errors = [
        out
        for cell in nb.cells
        if cell.cell_type == "code"
        for out in cell.get("outputs", [])
        if out.get("output_type") == "error"
    ]
    assert not errors, f"{path.name}: error outputs {errors}"
    print(f"{path.name}: executed in {elapsed:.1f} s")


# -- notebook_utils ----------------------------------------------------------------------------


def test_test_mode_parses_yes_no_words():
    """``in_test_mode`` is true for 1/true/yes, false for unset/0/false/no, and rejects the rest
    naming the variable; ``choose`` follows it."""
    assert in_test_mode({TEST_MODE_VARIABLE: "1"})
    assert in_test_mode({TEST_MODE_VARIABLE: " True "})
    assert not in_test_mode({})
    assert not in_test_mode({TEST_MODE_VARIABLE: "0"})
    assert not in_test_mode({TEST_MODE_VARIABLE: "no"})
    with pytest.raises(ConfigError, match=TEST_MODE_VARIABLE):
        in_test_mode({TEST_MODE_VARIABLE: "maybe"})
    assert choose("full", "short", {TEST_MODE_VARIABLE: "yes"}) == "short"
    assert choose("full", "short", {}) == "full"


def test_plot_per_axis_draws_each_series_on_three_axes():
    """``plot_per_axis`` makes three axes with one line per series (desired dashed) and one
    marker line per marker set, and rejects a series of the wrong shape."""
    import numpy as np

    from loco_drake.notebook_utils import figure_png, plot_per_axis

    t = np.linspace(0.0, 1.0, 11)
    values = np.column_stack([t, 2 * t, 3 * t])
    fig = plot_per_axis(t, {"desired a": values, "b": -values}, markers={"m": (t[:2], values[:2])})
    axes = fig.get_axes()
    assert len(axes) == 3
    for k, ax in enumerate(axes):
        lines = ax.get_lines()
        assert len(lines) == 3
        assert lines[0].get_linestyle() == "--" and lines[1].get_linestyle() == "-"
        np.testing.assert_allclose(lines[1].get_ydata(), -values[:, k], atol=0.0)
    assert figure_png(fig).startswith(b"\x89PNG")
    with pytest.raises(ConfigError):
        plot_per_axis(t, {"bad": values[:, :2]})


def test_as_table_formats_rows():
    """``as_table`` writes one markdown row per key, floats to 4 significant digits."""
    table = as_table({"a": 1.234567, "b": True, "c": "x"}, ["a", "b"])
    assert table.splitlines() == [
        "| key | value |",
        "| --- | --- |",
        "| a | 1.235 |",
        "| b | True |",
    ]
