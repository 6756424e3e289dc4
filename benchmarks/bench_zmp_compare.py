"""DCM replanning side by side with Drake's ``ZmpPlanner`` (run: ``python -m benchmarks``).

Both planners get the same footstep plan turned into the same eCMP (= ZMP on flat ground)
waypoints by :func:`loco_drake.walking.walking_plan.ecmp_waypoints`, joined by the quintic
blend (5.34).  The DCM planner takes the waypoints directly; ``ZmpPlanner`` takes that blend
written exactly as a degree-5 ``PiecewisePolynomial`` (x, y only, fixed CoM height
``Δz_vrp``), so both plan for the identical ZMP function.

:func:`run` times one replanning (median and p99) on a flat 4-step walk (heel→toe and
constant eCMP per foot) and on 4 steps of +0.12 m stairs (``ZmpPlanner`` cannot represent the
height change: timing only), and on flat ground measures how far the CoM trajectories of the
two plans differ.  :func:`run_scaling` times both planners against the preview length
(2–10 steps) on the previews of :mod:`benchmarks.bench_dcm_plan`.
"""

from __future__ import annotations

import logging
import math
from contextlib import contextmanager

import numpy as np
from pydrake.planning import ZmpPlanner
from pydrake.polynomial import Polynomial
from pydrake.trajectories import PiecewisePolynomial

from benchmarks import bench_dcm_plan
from benchmarks.runner import time_interleaved, timing_row
from loco_drake.walking.dcm_plan import DcmPlan, DcmPlanner, plan_dcm
from loco_drake.walking.footstep_generation import stairs_walk, straight_walk
from loco_drake.walking.footsteps import FootstepPlan
from loco_drake.walking.walking_plan import ecmp_waypoints, transition_durations

DZ_VRP = 0.8  #: VRP height above the eCMP = ZmpPlanner's CoM height [m]
G = 9.81  #: gravity [m/s²]
STEP_TIME, DOUBLE_SUPPORT = 0.8, 0.2  #: [s]
HEEL, TOE = -0.03, 0.05  #: eCMP offsets along the foot from the sole centre [m]
PEER = "Drake ZmpPlanner"
RATIO_TARGET = 3.0  #: ZmpPlanner time / DCM replanning time, at least


def footstep_plan(terrain: str) -> FootstepPlan:
    """4 steps of 0.3 m after a side-by-side start (6 footholds), flat or up +0.12 m stairs.

    The stairs plan has the same footholds raised by 0.12 m per tread (the last step closes
    the feet on the top tread).
    """
    timing = {"step_time": STEP_TIME, "double_support_time": DOUBLE_SUPPORT}
    if terrain == "flat":
        return straight_walk(num_steps=6, step_length=0.3, step_width=0.2, **timing)
    if terrain == "stairs":
        return stairs_walk((0.12, 0.12, 0.12), tread_length=0.3, step_width=0.2, **timing)[0]
    raise ValueError(f"terrain={terrain!r} must be 'flat' or 'stairs'")


def waypoints(plan: FootstepPlan, heel: float = HEEL, toe: float = TOE):
    """eCMP waypoints (N, 3) [m] and transition durations (N-1,) [s] of the whole plan."""
    n = 2 * plan.num_steps
    W = ecmp_waypoints(plan, plan.footholds, heel, toe)
    return W, np.array(transition_durations(plan, 0, n - 1))


def zmp_trajectory(W: np.ndarray, T: np.ndarray) -> PiecewisePolynomial:
    """The eCMP blend (5.34) in x, y as a degree-5 PiecewisePolynomial (2×1 values).

    Per transition ``r(t) = r_i + Δ (10τ³ - 15τ⁴ + 6τ⁵)``, ``τ = t/T_i`` (local time).
    """
    polys = []
    for i, Ti in enumerate(T):
        d = W[i + 1, :2] - W[i, :2]
        m = np.empty((2, 1), dtype=object)
        for k in range(2):
            m[k, 0] = Polynomial(
                np.array(
                    [W[i, k], 0.0, 0.0, 10 * d[k] / Ti**3, -15 * d[k] / Ti**4, 6 * d[k] / Ti**5]
                )
            )
        polys.append(m)
    return PiecewisePolynomial(polys, [0.0, *np.cumsum(T).tolist()])


def zmp_first_order_hold(W: np.ndarray, T: np.ndarray) -> PiecewisePolynomial:
    """Linear interpolation of the x, y waypoints (ZmpPlanner's cheapest input)."""
    return PiecewisePolynomial.FirstOrderHold([0.0, *np.cumsum(T).tolist()], W[:, :2].T.copy())


def consistent_initial_state(plan: DcmPlan) -> np.ndarray:
    """ZmpPlanner's ``x0 = [c; ċ]`` (4,): CoM on the first waypoint, moving so that its
    DCM ``c + b ċ`` equals the plan's initial DCM ``ξ_ini,0`` (x, y)."""
    c0 = plan.ecmp_waypoints[0, :2]
    return np.concatenate([c0, (plan.xi_ini[0, :2] - c0) / plan.b])


def dcm_com(plan: DcmPlan, c0: np.ndarray, ts: np.ndarray) -> np.ndarray:
    """CoM (M, 2) [m] of ``ẋ = (ξ - x)/b`` (5.20) from ``x(ts[0]) = c0`` on the grid ``ts``.

    Exact for ξ linear between grid points; the error is below ``dt² max|ξ̈| / 8``.
    """
    xi = plan.sample_many(ts)[0][:, :2]
    x = np.empty_like(xi)
    x[0] = c0
    b = plan.b
    for j in range(1, len(ts)):
        dt = ts[j] - ts[j - 1]
        slope = (xi[j] - xi[j - 1]) / dt
        x[j] = xi[j] - b * slope + math.exp(-dt / b) * (x[j - 1] - xi[j - 1] + b * slope)
    return x


def com_agreement(W, T, R: float, dt: float) -> dict:
    """CoM of both plans on flat ground and their differences [m], whole plan and interior.

    The interior leaves out the first and the last step (``STEP_TIME`` at each end).
    """
    plan = plan_dcm(W, T, DZ_VRP, G)
    zmp = ZmpPlanner()
    zmp.Plan(
        zmp_trajectory(W, T), consistent_initial_state(plan), DZ_VRP, G, np.eye(2), R * np.eye(2)
    )
    ts = np.arange(0.0, plan.duration + 0.5 * dt, dt)
    ts[-1] = min(ts[-1], plan.duration)
    com = zmp.get_nominal_com()
    diff = np.array([com.value(t)[:, 0] for t in ts]) - dcm_com(
        plan, plan.ecmp_waypoints[0, :2], ts
    )
    inner = diff[(ts >= STEP_TIME) & (ts <= plan.duration - STEP_TIME)]
    return {
        "rms": np.sqrt(np.mean(inner**2, axis=0)),
        "max": np.abs(inner).max(axis=0),
        "max_whole": float(np.abs(diff).max()),
    }


def _timing_rows(case: str, W: np.ndarray, T: np.ndarray, rounds: int) -> list[dict]:
    planner = DcmPlanner(DZ_VRP, G)
    plan = planner.plan(W, T)
    x0 = consistent_initial_state(plan)
    quintic, foh = zmp_trajectory(W, T), zmp_first_order_hold(W, T)
    zmp = ZmpPlanner()
    eye = np.eye(2)
    R = 0.1 * eye  # Drake's default
    t = time_interleaved(
        {
            "fast": lambda: planner.plan(W, T, validate=False),
            "validated": lambda: plan_dcm(W, T, DZ_VRP, G),
            "zmp": lambda: zmp.Plan(quintic, x0, DZ_VRP, G, eye, R),
            "zmp_foh": lambda: zmp.Plan(foh, x0, DZ_VRP, G, eye, R),
            "zmp_build": lambda: zmp.Plan(zmp_trajectory(W, T), x0, DZ_VRP, G, eye, R),
        },
        rounds,
    )
    headline = timing_row(
        case,
        "plan: DcmPlanner.plan(validate=False) vs ZmpPlanner.Plan",
        t["fast"],
        PEER,
        t["zmp"],
        target=f"ratio ≥ {RATIO_TARGET:g}",
    )
    headline["target_met"] = headline["ratio"] >= RATIO_TARGET
    return [
        headline,
        timing_row(
            case, "plan: plan_dcm (validated) vs ZmpPlanner.Plan", t["validated"], PEER, t["zmp"]
        ),
        timing_row(
            case,
            "plan from waypoints: DcmPlanner.plan vs PiecewisePolynomial + Plan",
            t["fast"],
            PEER,
            t["zmp_build"],
        ),
        timing_row(
            case,
            "plan: DcmPlanner.plan vs Plan on a FirstOrderHold ZMP",
            t["fast"],
            PEER,
            t["zmp_foh"],
            note="not the same ZMP (linear instead of quintic "
            "blends): the cheapest input ZmpPlanner takes",
        ),
    ]


def _agreement_rows(case: str, W, T, dt: float) -> list[dict]:
    rows = []
    for R, label in ((0.1, "R = 0.1 (Drake default)"), (1e-6, "R = 1e-6")):
        a = com_agreement(W, T, R, dt)
        for stat in ("rms", "max"):
            for k, axis in enumerate("xy"):
                rows.append(
                    {
                        "case": case,
                        "metric": f"CoM difference {axis}, {stat}, interior, {label}",
                        "unit": "m",
                        "value": float(a[stat][k]),
                        "peer": PEER,
                    }
                )
        rows.append(
            {
                "case": case,
                "metric": f"CoM difference max over x and y, whole plan, {label}",
                "unit": "m",
                "value": a["max_whole"],
                "peer": PEER,
            }
        )
    return rows


def run(quick: bool = False) -> list[dict]:
    """Timing (all cases) and CoM agreement (flat cases) of the two planners."""
    rounds, dt = (4, 0.01) if quick else (600, 0.0005)
    rows = []
    for case, terrain, heel, toe in (
        ("flat, heel→toe", "flat", HEEL, TOE),
        ("flat, constant eCMP", "flat", 0.0, 0.0),
        ("stairs +0.12 m, heel→toe", "stairs", HEEL, TOE),
    ):
        W, T = waypoints(footstep_plan(terrain), heel, toe)
        rows += _timing_rows(case, W, T, rounds)
        if terrain == "flat":
            rows += _agreement_rows(case, W, T, dt)
    rows[-4]["note"] = (
        "ZmpPlanner plans in x, y at a fixed height: it ignores the "
        "stair heights, the DCM plan follows them"
    )
    return rows


@contextmanager
def _quiet_drake():
    """Silence Drake's warning that a preview's ZMP does not end on a constant segment."""
    logger = logging.getLogger("drake")
    level = logger.level
    logger.setLevel(logging.ERROR)
    try:
        yield
    finally:
        logger.setLevel(level)


def run_scaling(quick: bool = False) -> list[dict]:
    """Planner time against preview length, on :func:`bench_dcm_plan.preview` waypoints.

    These previews end on a heel→toe transition (the robot is still walking at the
    horizon); ZmpPlanner warns that the ZMP does not end stationary and, like the DCM
    terminal constraint, holds the final ZMP after the horizon.
    """
    with _quiet_drake():
        return _scaling(quick)


def _scaling(quick: bool) -> list[dict]:
    steps_list, rounds = ((2, 4), 2) if quick else (range(2, 11), 300)
    planner = DcmPlanner(bench_dcm_plan.DZ_VRP, G)
    rows = []
    for steps in steps_list:
        W, T = bench_dcm_plan.preview(steps, np.random.default_rng(steps))
        quintic = zmp_trajectory(W, T)
        x0 = consistent_initial_state(planner.plan(W, T))
        zmp = ZmpPlanner()
        t = time_interleaved(
            {
                "validated": lambda W=W, T=T: plan_dcm(W, T, bench_dcm_plan.DZ_VRP, G),
                "fast": lambda W=W, T=T: planner.plan(W, T, validate=False),
                "zmp": lambda q=quintic, x0=x0, z=zmp: z.Plan(q, x0, bench_dcm_plan.DZ_VRP, G),
            },
            rounds,
        )
        case = f"{steps} steps ({len(T)} transitions)"
        row = timing_row(case, "plan_dcm (validated)", t["validated"], PEER, t["zmp"])
        if steps == 4:
            row.update(target="≤ 25 µs", target_met=row["value"] <= 25.0)
        rows += [
            row,
            timing_row(case, "DcmPlanner.plan(validate=False)", t["fast"], PEER, t["zmp"]),
        ]
    return rows
