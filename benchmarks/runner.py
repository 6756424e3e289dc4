"""Runner of the benchmarks: registry, timing, machine description, results files.

``python -m benchmarks [--quick] [--only NAME ...] [--out DIR] [--list]`` runs the
registered benchmarks and writes ``results.json`` and ``results.md`` into ``--out``
(default: this directory).  The protocol a benchmark follows is described in
``benchmarks/README.md``: a function ``run(quick: bool) -> list[dict]`` returning rows with
the keys of :data:`REQUIRED_KEYS` (and optionally :data:`OPTIONAL_KEYS`).

Benchmarks are found in two ways:

- :data:`REGISTRY` names ``"module:function"`` entries explicitly (several benchmarks may
  live in one module);
- every other module ``benchmarks/bench_<name>.py`` that defines ``run`` is included
  automatically under ``<name>``.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import importlib.metadata
import json
import math
import os
import pkgutil
import platform
import subprocess
import sys
import time
import traceback
from collections.abc import Callable
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent

#: Explicit entries ``name -> "module:function"``; modules may also be discovered.
REGISTRY: dict[str, str] = {
    "zmp_compare": "benchmarks.bench_zmp_compare:run",
    "dcm_scaling": "benchmarks.bench_zmp_compare:run_scaling",
}

REQUIRED_KEYS = {"case": str, "metric": str, "unit": str, "value": float}
OPTIONAL_KEYS = {
    "p99": float,
    "peer": str,
    "peer_value": float,
    "peer_p99": float,
    "ratio": float,
    "target": str,
    "target_met": bool,
    "note": str,
}


# -- discovery ------------------------------------------------------------------------------
def discover(
    path: Path = HERE, package: str = "benchmarks", registry: dict[str, str] | None = None
) -> dict[str, str]:
    """All benchmarks: ``registry`` plus the ``bench_<name>.py`` modules that define ``run``.

    Args:
        path: directory of the package holding the benchmark modules.
        package: its import name.
        registry: explicit entries ``name -> "module:function"`` (default :data:`REGISTRY`);
            their modules are not scanned.

    A module that fails to import is still listed (as ``"module:run"``), so that running it
    reports the import error instead of skipping the benchmark silently.
    """
    found = dict(REGISTRY if registry is None else registry)
    taken = {entry.split(":")[0] for entry in found.values()}
    for info in sorted(pkgutil.iter_modules([str(path)]), key=lambda m: m.name):
        module = f"{package}.{info.name}"
        if not info.name.startswith("bench_") or module in taken:
            continue
        try:
            has_run = callable(getattr(importlib.import_module(module), "run", None))
        except Exception:  # noqa: BLE001 - reported when the benchmark is run
            has_run = True
        if has_run:
            found.setdefault(info.name.removeprefix("bench_"), f"{module}:run")
    return found


def load(entry: str) -> Callable[..., list]:
    """The function named by ``"module:function"``."""
    module, _, name = entry.partition(":")
    return getattr(importlib.import_module(module), name)


# -- timing ---------------------------------------------------------------------------------
def time_interleaved(
    fns: dict[str, Callable[[], object]], rounds: int, inner: int = 5, warmup: int = 20
) -> dict[str, np.ndarray]:
    """Per-call wall times [µs] of each function, the functions taking turns.

    Each of ``rounds`` rounds calls every function ``inner`` times in a row, each call timed
    alone with ``time.perf_counter``.  Taking turns exposes all functions to the same
    machine load; the consecutive calls keep the median a warm-cache figure (the first call
    of each turn runs on caches another function just used, and shows in the p99).

    Returns:
        ``{name: (rounds * inner,) array of µs}``.
    """
    for _ in range(warmup):
        for fn in fns.values():
            fn()
    gc.collect()
    out = {name: np.empty(rounds * inner) for name in fns}
    clock = time.perf_counter
    items = [(fn, out[name]) for name, fn in fns.items()]
    for r in range(rounds):
        for fn, samples in items:
            for k in range(r * inner, (r + 1) * inner):
                t0 = clock()
                fn()
                samples[k] = clock() - t0
    return {name: t * 1e6 for name, t in out.items()}


def stats(samples: np.ndarray) -> tuple[float, float]:
    """``(median, 99th percentile)`` of timing samples."""
    return float(np.median(samples)), float(np.percentile(samples, 99))


def timing_row(case, metric, ours, peer_name=None, peer=None, **extra) -> dict:
    """A row for a time [µs]: median and p99 of ``ours`` (and of ``peer``, with the ratio
    ``peer median / our median``)."""
    med, p99 = stats(ours)
    row = {"case": case, "metric": metric, "unit": "µs", "value": med, "p99": p99}
    if peer is not None:
        pmed, pp99 = stats(peer)
        row.update(peer=peer_name, peer_value=pmed, peer_p99=pp99, ratio=pmed / med)
    row.update(extra)
    return row


# -- rows and machine -----------------------------------------------------------------------
def check_rows(name: str, rows) -> list[dict]:
    """Validate rows of benchmark ``name`` against the protocol; return them as plain dicts.

    Raises:
        ValueError: a row misses a required key, has a wrongly typed or non-finite value.
    """
    if not isinstance(rows, list) or not rows:
        raise ValueError(f"benchmark {name!r} returned {type(rows).__name__}, not a list of rows")
    clean = []
    for i, row in enumerate(rows):
        missing = set(REQUIRED_KEYS) - set(row)
        if missing:
            raise ValueError(f"{name} row {i} misses keys {sorted(missing)}")
        out = {}
        for key, value in row.items():
            kind = {**REQUIRED_KEYS, **OPTIONAL_KEYS}.get(key)
            if kind is float:
                value = float(value)
                if not math.isfinite(value):
                    raise ValueError(f"{name} row {i}: {key}={value!r} must be finite")
            elif kind is bool:
                value = bool(value)
            elif kind is str:
                value = str(value)
            out[key] = value
        clean.append(out)
    return clean


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _version(dist: str) -> str | None:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return None


def _git_commit() -> str | None:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=HERE,
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None


def machine() -> dict:
    """Description of the machine and software the benchmarks ran on."""
    affinity = getattr(os, "sched_getaffinity", None)
    return {
        "cpu_model": _cpu_model(),
        "cores": os.cpu_count(),
        "cores_usable": len(affinity(0)) if affinity else os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "drake": _version("drake"),
        "loco_drake": _version("loco-drake"),
        "git_commit": _git_commit(),
        "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "load_average_1min": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
    }


# -- running --------------------------------------------------------------------------------
def run_all(names: list[str], quick: bool, available: dict[str, str]) -> dict:
    """Run the named benchmarks; a failing one is recorded with its error, the rest go on."""
    results = {}
    for name in names:
        t0 = time.perf_counter()
        try:
            rows = check_rows(name, load(available[name])(quick=quick))
            error = None
        except Exception as exc:  # noqa: BLE001 - recorded, reported, exit status 1
            rows, error = [], f"{type(exc).__name__}: {exc}"
            traceback.print_exc()
        seconds = time.perf_counter() - t0
        results[name] = {"entry": available[name], "seconds": seconds, "error": error, "rows": rows}
        status = "FAILED" if error else f"{len(rows)} rows"
        print(f"{name}: {status} in {seconds:.1f} s", file=sys.stderr)
    return results


def _fmt(value: float | None, unit: str = "") -> str:
    if value is None:
        return ""
    a = abs(value)
    text = (
        f"{value:.3g}"
        if a and (a < 1e-2 or a >= 1e4)
        else f"{value:.4g}"
        if a < 10
        else (f"{value:.1f}")
    )
    return f"{text} {unit}".strip()


def markdown(report: dict) -> str:
    """The results as markdown: the machine, then one table per benchmark."""
    m = report["machine"]
    lines = [
        "# Benchmark results",
        "",
        (
            f"Generated by `python -m benchmarks{' --quick' if report['quick'] else ''}` on "
            f"{m['date']} (commit {m['git_commit'] or 'unknown'})."
        ),
        "",
        (
            f"- CPU: {m['cpu_model']}, {m['cores']} cores ({m['cores_usable']} usable), "
            f"load average {_fmt(m.get('load_average_1min'))} at the start"
        ),
        f"- {m['platform']}",
        f"- Python {m['python']}, numpy {m['numpy']}, Drake {m['drake']}",
        "",
        (
            "Times are wall-clock per call: median (p99 in brackets) over many individually "
            "timed calls. Ratio = peer median / our median, both measured in the same run, "
            "the two taking turns. See `benchmarks/README.md` for what each row measures."
        ),
    ]
    for name, res in report["benchmarks"].items():
        lines += ["", f"## {name}", ""]
        if res["error"]:
            lines += [f"FAILED: `{res['error']}`"]
            continue
        lines += [
            "| case | metric | ours | peer | peer value | ratio | target |",
            "|---|---|---|---|---|---|---|",
        ]
        for r in res["rows"]:
            unit = r["unit"]
            ours = _fmt(r["value"], unit)
            if "p99" in r:
                ours += f" ({_fmt(r['p99'])})"
            peer = _fmt(r.get("peer_value"), unit)
            if "peer_p99" in r:
                peer += f" ({_fmt(r['peer_p99'])})"
            ratio = f"{r['ratio']:.1f}×" if "ratio" in r else ""
            target = r.get("target", "")
            if "target_met" in r:
                target += " ✓" if r["target_met"] else " ✗"
            cells = (r["case"], r["metric"], ours, r.get("peer", ""), peer, ratio, target)
            lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
        notes = [f"- {r['case']}, {r['metric']}: {r['note']}" for r in res["rows"] if "note" in r]
        lines += ["", *notes] if notes else []
    return "\n".join(lines) + "\n"


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.split("\n")[0])
    p.add_argument(
        "--quick",
        action="store_true",
        help="tiny configuration (a few seconds), for the test suite",
    )
    p.add_argument("--only", nargs="+", metavar="NAME", help="run only these benchmarks")
    p.add_argument(
        "--out",
        type=Path,
        default=HERE,
        help="directory for results.json and results.md (default: benchmarks/)",
    )
    p.add_argument("--list", action="store_true", help="list the benchmarks and exit")
    return p.parse_args(argv)


def main(argv=None) -> int:
    """Command line entry point; exit status 0 if every benchmark ran, 1 if one failed,
    2 for an unknown benchmark name."""
    args = parse_args(argv)
    available = discover()
    if args.list:
        for name, entry in available.items():
            print(f"{name:16s} {entry}")
        return 0
    names = args.only or list(available)
    unknown = [n for n in names if n not in available]
    if unknown:
        print(
            f"error: unknown benchmark(s) {unknown}; available: {sorted(available)}",
            file=sys.stderr,
        )
        return 2
    report = {"machine": machine(), "quick": args.quick, "benchmarks": {}}
    report["benchmarks"] = run_all(names, args.quick, available)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "results.json").write_text(json.dumps(report, indent=2, ensure_ascii=False) + "\n")
    (args.out / "results.md").write_text(markdown(report))
    print(f"wrote {args.out / 'results.json'} and {args.out / 'results.md'}", file=sys.stderr)
    return 1 if any(r["error"] for r in report["benchmarks"].values()) else 0
