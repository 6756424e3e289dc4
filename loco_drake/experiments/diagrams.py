"""Render the real system diagrams of the registered experiments to SVG (Drake's
``GetGraphvizString`` through graphviz)."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

from loco_drake.errors import ConfigError
from loco_drake.experiments.registry import get_experiment

#: Graphviz detail: one level of subsystems expanded.
MAX_DEPTH = 1


def diagram_svg(name: str) -> str:
    """SVG text of diagram ``name``."""
    experiment = get_experiment(name)
    dot = shutil.which("dot")
    if dot is None:
        raise ConfigError("graphviz's 'dot' is not installed (apt-get install graphviz)")
    graph = canonical_graphviz(experiment.diagram().GetGraphvizString(max_depth=MAX_DEPTH))
    result = subprocess.run([dot, "-Tsvg"], input=graph.encode(), capture_output=True,
                            check=True)
    return result.stdout.decode()


_SYSTEM_ID = re.compile(r"\b(s|_|cluster)(\d+)(?=\b|diagram|subsystems)")
_ADDRESS = re.compile(r"@[0-9a-f]{8,}")


def canonical_graphviz(graph: str) -> str:
    """Renumber Drake's system ids in order of appearance, drop the memory addresses of
    default system names and sort the edges, so renderings are reproducible.

    ``GetGraphvizString`` names nodes and clusters after the process-wide system ids, which
    depend on how many systems were created before.
    """
    ids: dict[str, str] = {}

    def renumber(match):
        number = ids.setdefault(match.group(2), str(len(ids) + 1))
        return match.group(1) + number

    lines = _ADDRESS.sub("", _SYSTEM_ID.sub(renumber, graph)).splitlines()
    edges = [i for i, line in enumerate(lines) if " -> " in line]
    for i, line in zip(edges, sorted(lines[i] for i in edges)):
        lines[i] = line  # edge order follows memory addresses: sort it
    return "\n".join(lines) + "\n"


def default_path(name: str) -> Path:
    """``diagrams/<name with underscores>.svg``."""
    return Path("diagrams") / f"{name.replace('-', '_')}.svg"


def write_diagram_svg(name: str, path=None) -> Path:
    """Write diagram ``name`` to ``path`` (default :func:`default_path`)."""
    svg = diagram_svg(name)
    path = Path(path) if path is not None else default_path(name)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(svg)
    return path
