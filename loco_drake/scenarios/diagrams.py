"""Render the real system diagrams to SVG (Drake's ``GetGraphvizString`` through graphviz)."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import check_choice

#: Graphviz detail: one level of subsystems expanded.
MAX_DEPTH = 1


def pointmass_walk_diagram():
    """The point-mass walking diagram of the ``crater`` scenario."""
    from loco_drake.scenarios.pointmass_walk import MakePointMassWalkDiagram, make_scenario

    return MakePointMassWalkDiagram(make_scenario("crater")).diagram


def walk_diagram():
    """The whole-body walking diagram of the ``flat`` scenario."""
    from loco_drake.scenarios.walk import walk_diagram as build

    return build()


def stand_diagram():
    """The standing-balance diagram."""
    from loco_drake.scenarios.stand import stand_diagram as build

    return build()


def pointmass_run_diagram():
    """The point-mass BID running diagram."""
    from loco_drake.scenarios.pointmass_run import pointmass_run_diagram as build

    return build()


def run_diagram():
    """The whole-body running diagram of the ``flat`` scenario."""
    from loco_drake.scenarios.run import run_diagram as build

    return build()


BUILDERS = {
    "pointmass-run": pointmass_run_diagram,
    "pointmass-walk": pointmass_walk_diagram,
    "run": run_diagram,
    "stand": stand_diagram,
    "walk": walk_diagram,
}


def diagram_svg(name: str) -> str:
    """SVG text of diagram ``name``."""
    check_choice("diagram", name, BUILDERS.keys())
    dot = shutil.which("dot")
    if dot is None:
        raise ConfigError("graphviz's 'dot' is not installed (apt-get install graphviz)")
    graph = canonical_graphviz(BUILDERS[name]().GetGraphvizString(max_depth=MAX_DEPTH))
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
