"""The robustness report of the bundled humanoid from finished campaigns.

    python -m benchmarks.campaign_report --map DIR --twin DIR --random DIR [DIR ...] \\
        --out benchmarks/campaigns

reads the ``summary.json`` of a walking push map (``campaign push``), of its expect-fall twin
(the same map with ``--set dcm.step_adjustment=false``) and of Monte-Carlo campaigns
(``campaign random``), and writes into ``--out``: ``walk_push_map.png`` (both maps per onset
phase), ``results.md`` (the boundaries per direction and phase, the counts and wall times,
the survival rates and error distributions) and a copy of each summary. It simulates
nothing.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

from loco_drake.campaigns.plots import compare_push_maps


def _load(folder: Path) -> dict:
    return json.loads((Path(folder) / "summary.json").read_text())


def _force(value) -> str:
    return "–" if value is None else f"{value:.0f}"


def _direction(angle: float) -> str:
    names = {0: "forward (+x)", 45: "forward left", 90: "left (+y)", 135: "backward left",
             180: "backward (−x)", 225: "backward right", 270: "right (−y)",
             315: "forward right"}
    return names.get(round(angle) % 360, f"{angle:g}°")


def boundary_table(maps: dict) -> list[str]:
    """Markdown rows: per direction and phase the survived / failed force [N] of each map."""
    labels = list(maps)
    header = "| direction | onset (fraction of the step) | " + " | ".join(
        f"{label}: survived / failed [N]" for label in labels) + " |"
    rows = [header, "| --- | --- |" + " --- |" * len(labels)]
    keyed = {label: {(b["angle_deg"], b["phase"]): b for b in s["boundaries"]}
             for label, s in maps.items()}
    for angle, phase in sorted(keyed[labels[0]], key=lambda k: (k[1], k[0])):
        cells = []
        for label in labels:
            b = keyed[label].get((angle, phase))
            cells.append("–" if b is None else
                         f"{_force(b['survived_n'])} / {_force(b['failed_n'])}")
        rows.append(f"| {angle:g}° {_direction(angle)} | {phase:g} | " + " | ".join(cells)
                    + " |")
    return rows


def campaign_lines(label: str, summary: dict) -> list[str]:
    """One line of counts and wall time."""
    c = summary["counts"]
    return [(f"- **{label}**: {c['cases']} simulations ({c['survived']} survived, "
            f"{c['cases'] - c['survived']} not, {c['errors']} errors) on "
            f"{summary['workers']} workers in {summary['wall_time_s'] / 60:.1f} min "
            f"(this run: {c['ran']} simulated, {c['resumed']} read back)")]


def random_lines(label: str, summary: dict) -> list[str]:
    """The survival rate and the error distributions of a Monte-Carlo campaign."""
    lines = campaign_lines(label, summary)
    lines.append(f"  - survival rate {100 * summary['survival_rate']:.1f} %")
    for key, stats in summary["metrics"].items():
        if stats:
            lines.append(f"  - `{key}` over {stats['count']} completed walks: median "
                         f"{stats['median']:.4f}, 95th percentile {stats['p95']:.4f}, max "
                         f"{stats['max']:.4f}")
    for key, value in summary["spec"]["distributions"].items():
        bounds = f"U({value['low']:g}, {value['high']:g})" if value["kind"] == "uniform" \
            else value["kind"]
        lines.append(f"  - `{key}` ~ {bounds}")
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--map", type=Path, required=True)
    parser.add_argument("--twin", type=Path)
    parser.add_argument("--random", type=Path, nargs="*", default=[])
    parser.add_argument("--out", type=Path, default=Path("benchmarks/campaigns"))
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    maps = {"step adjustment on": _load(args.map)}
    if args.twin is not None:
        maps["step adjustment off (twin)"] = _load(args.twin)
    compare_push_maps(args.out / "walk_push_map.png", maps,
                      "walking push recovery of the bundled humanoid, 0.1 s pushes at the "
                      "pelvis")
    lines = ["# Robustness campaigns of the bundled humanoid", "",
             ("Written by `python -m benchmarks.campaign_report` from the campaigns' "
             "`summary.json` (copied here)."), "", "![push map](walk_push_map.png)", "",
             "## Walking push map", ""]
    for label, summary in maps.items():
        lines += campaign_lines(label, summary)
    lines += [""] + boundary_table(maps) + [""]
    if args.random:
        lines += ["## Monte-Carlo", ""]
    for folder in args.random:
        summary = _load(folder)
        lines += random_lines(folder.name, summary) + [""]
        shutil.copy(folder / "monte_carlo_errors.png",
                    args.out / f"{folder.name}_errors.png")
        lines += [f"![{folder.name}]({folder.name}_errors.png)", ""]
        shutil.copy(folder / "summary.json", args.out / f"{folder.name}.summary.json")
    shutil.copy(args.map / "summary.json", args.out / "walk_push_map.summary.json")
    if args.twin is not None:
        shutil.copy(args.twin / "summary.json", args.out / "walk_push_map_twin.summary.json")
    (args.out / "results.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}/results.md and walk_push_map.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
