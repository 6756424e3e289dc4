"""Timing of one BID replanning (run: ``python -m benchmarks.bench_bid_plan``).

Prints the median and 99th percentile of one validated :func:`plan_bid` call, as a control
loop makes it every tick, in flight and in stance (frozen current profile), for both terminal
constraints and previews of 2 to 5 stances, and of one ``BidPlan.desired_force(t)``.
Target: ≤ 200 µs median for a 3-stance preview.

``run(quick)`` returns the same figures as rows for ``python -m benchmarks`` (``bid_plan``).
"""

from __future__ import annotations

import time

import numpy as np

from loco_drake.running import plan_bid

MASS = 50.0


def case(n: int, phase: str) -> dict:
    """Running at 2 m/s over slightly uneven floor with n previewed stances."""
    feet = np.array([[0.55 * (i + 1), 0.1 * (-1) ** i] for i in range(n)])
    z = 0.92 if phase == "flight" else 0.9
    zd = 0.3 if phase == "flight" else -1.0
    return {
        "com_position": np.array([0.0, 0.0, z]),
        "com_velocity": np.array([2.0, 0.0, zd]),
        "phase": phase,
        "time_in_phase": 0.0 if phase == "stance" else 0.05,
        "floor_heights": 0.03 * np.sin(np.arange(n)),
        "stance_times": np.full(n, 0.25),
        "apex_heights": np.full(n, 1.0),
        "touchdown_heights": np.full(n, 0.9),
        "desired_footholds": feet,
    }


TARGET_US = 200.0


def timings(fn, repeats: int = 3000, warmup: int = 100) -> np.ndarray:
    """Per-call times [µs] of ``fn`` over ``repeats`` single calls (after a warm-up)."""
    for _ in range(warmup):
        fn()
    out = np.empty(repeats)
    clock = time.perf_counter
    for r in range(repeats):
        t0 = clock()
        fn()
        out[r] = (clock() - t0) * 1e6
    return out


def main() -> None:
    print(f"{'N':>2} {'phase':>7} {'terminal':>9} | {'plan_bid µs med':>15} {'p99':>7}")
    for n in range(2, 6):
        for phase in ("flight", "stance"):
            for terminal in ("stop", "velocity"):
                c = case(n, phase)
                if phase == "stance":  # mid-stance with the profile frozen at touch-down
                    frozen = plan_bid(**c, terminal=terminal).coefficients[0]
                    c = dict(c, time_in_phase=0.1, current_stance_coefficients=frozen)
                t = timings(lambda c=c, terminal=terminal: plan_bid(**c, terminal=terminal))
                print(
                    f"{n:2d} {phase:>7} {terminal:>9} | {np.median(t):15.1f} "
                    f"{np.percentile(t, 99):7.1f}"
                )
    plan = plan_bid(**case(3, "flight"))
    s = timings(lambda: plan.desired_force(0.1, MASS))
    print(f"desired_force(t): median {np.median(s):.2f} µs, p99 {np.percentile(s, 99):.2f} µs")


def _stance_case(n: int, phase: str, terminal: str) -> dict:
    c = case(n, phase)
    if phase == "stance":  # mid-stance with the profile frozen at touch-down
        frozen = plan_bid(**c, terminal=terminal).coefficients[0]
        c = dict(c, time_in_phase=0.1, current_stance_coefficients=frozen)
    return c


def run(quick: bool) -> list[dict]:
    """Rows: one validated ``plan_bid`` call per preview length, phase and terminal, and
    one ``desired_force(t)``."""
    from benchmarks.runner import timing_row

    repeats, warmup = (20, 5) if quick else (2000, 100)
    rows = []
    for n in (2, 3) if quick else range(2, 6):
        for phase in ("flight", "stance"):
            for terminal in ("stop", "velocity"):
                c = _stance_case(n, phase, terminal)
                t = timings(lambda c=c, terminal=terminal: plan_bid(**c, terminal=terminal),
                            repeats, warmup)
                row = timing_row(f"{n} stances, {phase}, terminal {terminal}",
                                 "plan_bid (validated)", t)
                if n == 3:
                    row.update(target=f"≤ {TARGET_US:g} µs",
                               target_met=row["value"] <= TARGET_US)
                rows.append(row)
    plan = plan_bid(**case(3, "flight"))
    rows.append(timing_row("3 stances, flight", "BidPlan.desired_force(t)",
                           timings(lambda: plan.desired_force(0.1, MASS), repeats, warmup)))
    return rows


if __name__ == "__main__":
    main()
