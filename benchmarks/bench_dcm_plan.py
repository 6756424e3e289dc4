"""Timing of DCM replanning and sampling (run: ``python -m benchmarks.bench_dcm_plan``).

Prints the median and 99th percentile of one :func:`plan_dcm` call (validated, as a user
calls it, and the ``DcmPlanner.plan(validate=False)`` fast path) for previews of 2 to 10
steps with two transitions per step (heel→toe, toe→next heel), and of one
``DcmPlan.sample(t)``.
"""

from __future__ import annotations

import time

import numpy as np

from loco_drake.walking.dcm_plan import DcmPlanner, plan_dcm

DZ_VRP = 0.8


def preview(steps: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Waypoints (2 steps + 1, 3) and durations (2 steps,) of a heel-to-toe preview."""
    waypoints = [np.zeros(3)]
    for k in range(steps):
        heel = np.array([0.3 * (k + 1), 0.1 * (-1) ** k, 0.05 * rng.standard_normal()])
        waypoints += [heel, heel + [0.1, 0.0, 0.0]]
    durations = np.tile([0.15, 0.65], steps)
    return np.array(waypoints[: 2 * steps + 1]), durations


def timings(fn, repeats: int = 2000, inner: int = 10) -> np.ndarray:
    """Per-call times [µs] of ``fn`` from ``repeats`` batches of ``inner`` calls."""
    out = np.empty(repeats)
    clock = time.perf_counter
    for r in range(repeats):
        t0 = clock()
        for _ in range(inner):
            fn()
        out[r] = (clock() - t0) / inner * 1e6
    return out


def main() -> None:
    rng = np.random.default_rng(0)
    planner = DcmPlanner(DZ_VRP)
    print(
        f"{'steps':>5} {'trans':>5} | {'plan_dcm µs med':>15} {'p99':>7} | "
        f"{'fast path µs med':>16} {'p99':>7}"
    )
    for steps in range(2, 11):
        W, T = preview(steps, rng)
        a = timings(lambda W=W, T=T: plan_dcm(W, T, DZ_VRP))
        b = timings(lambda W=W, T=T: planner.plan(W, T, validate=False))
        print(
            f"{steps:5d} {len(T):5d} | {np.median(a):15.1f} {np.percentile(a, 99):7.1f} | "
            f"{np.median(b):16.1f} {np.percentile(b, 99):7.1f}"
        )
    W, T = preview(4, rng)
    plan = plan_dcm(W, T, DZ_VRP)
    for label, t in (
        ("sample(t), T=0.65 s (closed form)", 0.5),
        ("sample(t), T=0.10 s (series form)", None),
    ):
        if t is None:
            plan = plan_dcm(W, np.tile([0.1, 0.65], 4), DZ_VRP)
            t = 0.05
        s = timings(lambda plan=plan, t=t: plan.sample(t))
        print(f"{label}: median {np.median(s):.2f} µs, p99 {np.percentile(s, 99):.2f} µs")


if __name__ == "__main__":
    main()
