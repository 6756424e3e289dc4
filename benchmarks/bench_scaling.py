"""Scaling: QP time against contact points per foot, simulation RTF against model size.

(Planner time against preview length is ``dcm_scaling``, DCM plan and ``ZmpPlanner`` for
2–10 steps, and ``bid_plan``, the BID plan for 2–5 stances.)

**Contact points per foot, 4 vs 8.**  The layout ``DecisionLayout(corners_per_foot=...)``,
the force basis, the CoM-wrench rows and the model's corner Jacobians all take any number
of points, but two places fix 4: ``RobotConfig.validate`` checks ``sole_corners`` has shape
(4, 3), and ``WholeBodyControl`` builds ``DecisionLayout(n_act)`` with the default 4
corners instead of ``len(robot.sole_corners)``.  This benchmark works around both from the
outside (a config subclass validating the first 4 rows, ``DecisionLayout`` patched with
``corners_per_foot=8`` while the controller is built); the project code is unchanged.  The
8 points are the 4 sole corners plus the 4 edge midpoints (same support polygon, same
mean).  Both controllers replay the recorded standing-push states in turns: the whole tick
and its QP solve (54 → 86 variables).

**Model size.**  Standing RTF of ``loco_humanoid`` (22 actuated joints, 28 velocities) and
``loco_humanoid_no_arms`` (14, 20), simulated one after the other with the
``bench_simulation`` split.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from benchmarks.bench_simulation import simulate, simulation_rows
from benchmarks.qp_recording import record
from benchmarks.runner import time_interleaved, timing_row
from loco_drake.robots.config import RobotConfig, load_robot_config
from loco_drake.wbc.controller import WholeBodyControl
from loco_drake.wbc.inputs import ControllerInputs


def eight_point_config(robot: RobotConfig) -> RobotConfig:
    """``robot`` with the 4 sole corners plus the 4 edge midpoints."""
    c = np.asarray(robot.sole_corners, dtype=float)  # FL, FR, BL, BR
    mids = [(c[0] + c[1]) / 2, (c[2] + c[3]) / 2, (c[0] + c[2]) / 2, (c[1] + c[3]) / 2]
    return dataclasses.replace(robot, sole_corners=np.vstack((c, mids)).tolist())


def contact_point_rows(quick: bool) -> list[dict]:
    robot = load_robot_config("loco_humanoid")
    four = WholeBodyControl(robot)
    eight = WholeBodyControl(eight_point_config(robot))
    rec = record("stand", 0.0, 0.02, 1) if quick else record("stand", 0.45, 0.75, 1)
    states = [ControllerInputs(s.q, s.v, s.contact, s.com_force) for s in rec.inputs]
    n = len(states)
    diff = []
    for s in states:
        a, b = four.compute(s), eight.compute(s)
        diff.append(float(np.max(np.abs(a.torques - b.torques))))
    counters = {"4": 0, "8": 0}

    def ticker(kernel, key):
        def tick():
            k = counters[key] = (counters[key] + 1) % n
            kernel.compute(states[k])
        return tick

    four.reset_statistics()
    eight.reset_statistics()
    t = time_interleaved({"4": ticker(four, "4"), "8": ticker(eight, "8")},
                         rounds=4 if quick else 300, warmup=5 if quick else 50)
    solve4 = np.asarray(four.solve_times[-t["4"].size:]) * 1e6
    solve8 = np.asarray(eight.solve_times[-t["8"].size:]) * 1e6
    case = f"standing push, {n} states, 4 vs 8 points per foot"
    note = ("8 points from the robot config's sole_corners (corners and edge midpoints); "
            "ratio = 8-point time / 4-point time")
    return [
        timing_row(case, f"controller tick, 4 points ({four.layout.size} variables) vs 8 "
                   f"points ({eight.layout.size} variables)", t["4"], "8 points per foot",
                   t["8"], note=note),
        timing_row(case, "QP solve (DAQP), 4 vs 8 points per foot", solve4,
                   "8 points per foot", solve8),
        {"case": case, "metric": "max |τ_4 − τ_8| over the states (same support polygon)",
         "unit": "N m", "value": max(diff)},
        {"case": case, "metric": "QP failures, 4 / 8 points", "unit": "count",
         "value": float(four.failures + eight.failures)},
    ]


def model_size_rows(quick: bool) -> list[dict]:
    duration = 0.05 if quick else 3.0
    rows = []
    results = {}
    for robot in ("loco_humanoid", "loco_humanoid_no_arms"):
        results[robot] = res = simulate("stand", duration, robot)
        rows += [r for r in simulation_rows(res, f"stand, {robot}, {duration:g} s")
                 if r["metric"].startswith(("real-time", "wall time", "  plant",
                                            "  controller"))]
    big, small = results["loco_humanoid"], results["loco_humanoid_no_arms"]
    rows.append({"case": "stand, loco_humanoid / loco_humanoid_no_arms",
                 "metric": "wall time per tick, with arms / without arms", "unit": "×",
                 "value": big["total_us"] / small["total_us"],
                 "note": "22 vs 14 actuated joints (28 vs 20 velocities); run one after "
                         "the other"})
    if not quick:
        rows += imported_robot_rows(duration, big)
    return rows


def imported_robot_rows(duration: float, bundled: dict) -> list[dict]:
    """Standing ticks of the published humanoids (``talos``, ``g1``; the ``robots`` extra)
    against the bundled humanoid's ``bundled`` result of the same run."""
    import warnings

    from loco_drake.robots.config import load_robot_config
    from loco_drake.robots.ingest import robots_extra_installed
    from loco_drake.wbc.model import ControllerModel

    if not robots_extra_installed():
        return [{"case": "stand, published humanoids", "metric": "wall time per tick",
                 "unit": "-", "value": 0.0,
                 "note": "skipped: example-robot-data is not installed (the robots extra)"}]
    ours = ControllerModel(load_robot_config("loco_humanoid"))
    rows = []
    for robot in ("talos", "g1"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the ingestion notes of the published models
            model = ControllerModel(load_robot_config(robot))
            res = simulate("stand", duration, robot)
        rows += [r for r in simulation_rows(res, f"stand, {robot}, {duration:g} s")
                 if r["metric"].startswith(("wall time", "  plant", "  controller"))]
        rows.append({"case": f"stand, {robot} / loco_humanoid",
                     "metric": "wall time per tick", "unit": "×",
                     "value": res["total_us"] / bundled["total_us"],
                     "note": f"{model.num_actuators} vs {ours.num_actuators} actuated joints "
                             f"({model.num_velocities} vs {ours.num_velocities} velocities), "
                             f"mass {model.mass:.1f} kg; run right after the bundled one; "
                             f"QP failures {res['failures']}"})
    return rows


def run(quick: bool) -> list[dict]:
    """Contact-point and model-size scaling rows."""
    return contact_point_rows(quick) + model_size_rows(quick)


if __name__ == "__main__":
    for row in run(quick=False):
        print(row)
