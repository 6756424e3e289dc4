"""Benchmark of the whole-body QP controller: tick time per solver and standing real-time
factor.

Run from the repository root::

    python -m benchmarks.bench_wbc [--ticks N] [--stand-duration S] [--json FILE]

1. States are recorded from a short standing run with a torso push (so that the QP sees
   varying states and active sets).
2. For each solver path (DAQP adapter, OSQP and Clarabel through ``MathematicalProgram``)
   the controller tick is replayed over those states: median and p99 of the whole tick and
   of its parts (model evaluation, assembly, QP solve).
3. The standing simulation (plant at 1 ms, controller at 1 kHz, DAQP) is timed for its
   real-time factor, next to the plant alone with constant torques for reference.

Targets on the development machine: tick median <= 0.5 ms, standing RTF >= 1.5.

``run(quick)`` returns the same figures as rows for ``python -m benchmarks`` (``wbc``).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from pydrake.systems.analysis import Simulator

from benchmarks.runner import timing_row
from loco_drake.experiments import get_experiment
from loco_drake.experiments.config import PushConfig
from loco_drake.robots.config import load_robot_config
from loco_drake.wbc.config import WbcConfig
from loco_drake.wbc.controller import WholeBodyControl
from loco_drake.wbc.inputs import ControllerInputs

TARGET_TICK_MS = 0.5
TARGET_RTF = 1.5


def record_states(duration: float = 1.5) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, v, F_des) samples of a standing run with a 100 N push at 0.5 s."""
    stand = get_experiment("stand")
    push = PushConfig(force=100.0, direction="x", start=0.5, duration=0.1, height=0.25)
    built = stand.build(stand.make_config("push", duration=duration, push=push,
                                          pipelined_controller=False,
                                          log_period=0.005))
    simulator = Simulator(built.diagram)
    simulator.Initialize()
    simulator.AdvanceTo(duration)
    ctx = simulator.get_context()
    x = built.logs["state"].FindLog(ctx).data().T
    force = built.logs["force_desired"].FindLog(ctx).data().T
    n = min(len(x), len(force))
    nq = built.plant.num_positions(built.robot_instance)
    return x[:n, :nq], x[:n, nq:], force[:n]


def _stats(values) -> dict:
    ms = np.asarray(values) * 1e3
    return {"median_ms": float(np.median(ms)), "p99_ms": float(np.percentile(ms, 99))}


def bench_ticks(solver: str, states, ticks: int) -> dict:
    """Replay ``ticks`` controller ticks over the recorded states with ``solver``."""
    robot = load_robot_config("loco_humanoid")
    wbc = WholeBodyControl(robot, WbcConfig(solver=solver))
    q, v, force = states
    inputs = [ControllerInputs(q[k], v[k], (1, 1), force[k]) for k in range(len(q))]
    for i in range(20):  # warm up (workspace allocation, caches)
        wbc.compute(inputs[i % len(q)])
    wbc.reset_statistics()
    model_t, assemble_t = [], []
    for i in range(ticks):
        k = i % len(q)
        start = time.perf_counter()
        wbc.model.update(q[k], v[k])
        model_t.append(time.perf_counter() - start)
        start = time.perf_counter()
        wbc.assemble(inputs[k])
        assemble_t.append(time.perf_counter() - start)
    wbc.reset_statistics()
    for i in range(ticks):
        wbc.compute(inputs[i % len(q)])
    return {"solver": solver, "ticks": ticks, "failures": wbc.failures,
            "tick": _stats(wbc.tick_times), "solve": _stats(wbc.solve_times),
            "model": _stats(model_t), "assembly_incl_model": _stats(assemble_t)}


def bench_model_terms(states, rounds: int) -> tuple[dict, int]:
    """Per-call times [µs] of the controller model's terms (``ControllerModel.update``):
    the compiled tree dynamics against Drake's calls on a Context, taking turns over the
    recorded states; and the worst difference between the two over those states."""
    from benchmarks.runner import time_interleaved
    from loco_drake.wbc.model import ControllerModel

    robot = load_robot_config("loco_humanoid")
    compiled, drake = ControllerModel(robot), ControllerModel(robot, compiled=False)
    q, v, _ = states
    counter = {"compiled": 0, "drake": 0}

    def step(model, key):
        def call():
            k = counter[key] % len(q)
            counter[key] += 1
            model.update(q[k], v[k])
        return call

    times = time_interleaved({"compiled": step(compiled, "compiled"),
                              "drake": step(drake, "drake")}, rounds)
    worst = 0.0
    for k in range(len(q)):
        compiled.update(q[k], v[k])
        drake.update(q[k], v[k])
        for name in ("M", "bias", "task_jacobian", "task_bias", "corner_jacobians"):
            a, b = np.asarray(getattr(compiled, name)), np.asarray(getattr(drake, name))
            worst = max(worst, float(np.abs(a - b).max() / max(1.0, np.abs(b).max())))
    return times, worst


def bench_stand(duration: float) -> dict:
    """Real-time factor of the standing simulation (controller at 1 kHz, DAQP)."""
    stand = get_experiment("stand")
    built = stand.build(stand.make_config("still", duration=duration,
                                          pipelined_controller=False))
    simulator = Simulator(built.diagram)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(duration)
    wall = time.perf_counter() - start
    kernel = built.controller.kernel
    return {"sim_time_s": duration, "wall_time_s": wall, "realtime_factor": duration / wall,
            "controller_wall_s": float(np.sum(kernel.tick_times)),
            "tick": _stats(kernel.tick_times), "failures": kernel.failures}


def bench_plant_only(duration: float = 0.5) -> dict:
    """Real-time factor of the same plant with the controller replaced by constant torques
    (the nominal QP torques): the simulation cost without the controller."""
    from benchmarks.bench_simulation import plant_alone

    alone = plant_alone(duration)
    return {"sim_time_s": alone["duration"], "wall_time_s": alone["wall"],
            "realtime_factor": alone["rtf"], "step_ms": alone["step_us"] * 1e-3}


def run(quick: bool) -> list[dict]:
    """Rows: tick and its parts per solver (ratio: other solver's tick / DAQP's), the
    standing RTF and the plant alone (tiny sizes with ``quick``)."""
    states = record_states(0.05 if quick else 1.5)
    ticks = 10 if quick else 1000
    results = [bench_ticks(s, states, ticks) for s in ("daqp", "osqp", "clarabel")]
    rows = []
    daqp = results[0]
    case = f"standing push states, {ticks} ticks"
    for r in results:
        tick = {"case": case, "metric": f"controller tick, solver {r['solver']}", "unit": "µs",
                "value": r["tick"]["median_ms"] * 1e3, "p99": r["tick"]["p99_ms"] * 1e3}
        if r["solver"] == "daqp":
            tick.update(target=f"≤ {TARGET_TICK_MS * 1e3:g} µs",
                        target_met=r["tick"]["median_ms"] <= TARGET_TICK_MS)
        else:
            tick.update(peer=f"same controller, {r['solver']}",
                        peer_value=tick["value"], peer_p99=tick["p99"],
                        value=daqp["tick"]["median_ms"] * 1e3, p99=daqp["tick"]["p99_ms"] * 1e3,
                        metric=f"controller tick, DAQP vs {r['solver']}")
            tick["ratio"] = tick["peer_value"] / tick["value"]
        rows.append(tick)
        for part, key in (("QP solve", "solve"), ("model evaluation", "model"),
                          ("assembly incl. model", "assembly_incl_model")):
            rows.append({"case": case, "metric": f"{part}, solver {r['solver']}", "unit": "µs",
                         "value": r[key]["median_ms"] * 1e3, "p99": r[key]["p99_ms"] * 1e3})
        rows.append({"case": case, "metric": f"QP failures, solver {r['solver']}",
                     "unit": "count", "value": float(r["failures"])})
    times, worst = bench_model_terms(states, 20 if quick else 400)
    model_case = f"standing push states, {len(states[0])} states"
    rows.append(timing_row(model_case, "model terms: compiled tree dynamics vs Drake's calls",
                           times["compiled"], "Drake: CalcMassMatrix, CalcInverseDynamics, "
                           "Jacobians, bias accelerations", times["drake"]))
    rows.append({"case": model_case, "metric": "model terms, compiled − Drake, max relative",
                 "unit": "-", "value": worst,
                 "note": "M, bias, task Jacobians and J̇v, corner Jacobians; relative to the "
                         "largest entry of each term (at least 1)"})
    stand = bench_stand(0.05 if quick else 5.0)
    rows.append({"case": f"standing, {stand['sim_time_s']:g} s", "metric": "real-time factor",
                 "unit": "×", "value": stand["realtime_factor"], "target": f"≥ {TARGET_RTF}",
                 "target_met": stand["realtime_factor"] >= TARGET_RTF})
    plant = bench_plant_only(0.05 if quick else 0.5)
    rows.append({"case": f"plant alone, {plant['sim_time_s']:g} s",
                 "metric": "real-time factor, constant torques", "unit": "×",
                 "value": plant["realtime_factor"]})
    return rows


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=2000, help="ticks per solver")
    parser.add_argument("--stand-duration", type=float, default=5.0, help="[s]")
    parser.add_argument("--solvers", default="daqp,osqp,clarabel")
    parser.add_argument("--json", default=None, help="write the results to this file")
    args = parser.parse_args(argv)
    states = record_states()
    results = {"ticks": [bench_ticks(s, states, args.ticks) for s in args.solvers.split(",")],
               "stand": bench_stand(args.stand_duration),
               "plant_only": bench_plant_only()}
    print(f"{'solver':10s} {'tick med':>9s} {'tick p99':>9s} {'solve med':>9s} "
          f"{'solve p99':>9s} {'model':>7s} {'assembly':>9s}  [ms]")
    for r in results["ticks"]:
        print(f"{r['solver']:10s} {r['tick']['median_ms']:9.3f} {r['tick']['p99_ms']:9.3f} "
              f"{r['solve']['median_ms']:9.3f} {r['solve']['p99_ms']:9.3f} "
              f"{r['model']['median_ms']:7.3f} {r['assembly_incl_model']['median_ms']:9.3f}"
              f"   failures {r['failures']}")
    stand, plant = results["stand"], results["plant_only"]
    print(f"standing RTF {stand['realtime_factor']:.2f} (target >= {TARGET_RTF}); "
          f"tick median {stand['tick']['median_ms']:.3f} ms (target <= {TARGET_TICK_MS}); "
          f"plant alone RTF {plant['realtime_factor']:.2f} ({plant['step_ms']:.3f} ms/step)")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)
    return results


if __name__ == "__main__":
    main()
