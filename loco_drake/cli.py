"""The ``loco-drake`` command line.

Each subcommand parses its arguments and calls a ``run_scenario``-style function; bad input
prints one line ``loco-drake: error: ...`` and exits 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from loco_drake.errors import LocoDrakeError
from loco_drake.robots.config import load_robot_config


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line and exit 2."""

    def error(self, message):
        self.exit(2, f"loco-drake: error: {message}\n")


PIPELINED_HELP = ("compute the whole-body QP in a second process (uses a second"
                  " CPU core; one control period more latency)")


def _add_common(p, command):
    p.add_argument("--scenario", default="flat", help="scenario name (see `loco-drake scenarios`)")
    p.add_argument("--duration", type=float, default=None, help="simulated time [s]")
    p.add_argument("--out", type=Path, default=None,
                   help=f"output directory (default out/{command}/<scenario>/)")
    p.add_argument("--no-html", action="store_true", help="do not write replay.html")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="loco-drake", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    pm = sub.add_parser("pointmass", help="reduced-model (point-mass biped) simulations")
    pm_sub = pm.add_subparsers(dest="gait", required=True, parser_class=_Parser)
    walk = pm_sub.add_parser("walk", help="DCM walking of a point mass on point feet (§5.4.1)")
    _add_common(walk, "pointmass-walk")
    walk.add_argument("--no-observer", action="store_true",
                      help="switch the disturbance observer (and leaning) off")
    run = pm_sub.add_parser("run", help="BID running of a point mass on point feet (§6.8.1)")
    _add_common(run, "pointmass-run")
    run.add_argument("--lateral-force", type=float, default=None,
                     help="lateral perturbation [N] of the stepping-stones scenarios")
    walk = sub.add_parser("walk", help="whole-body DCM walking of the humanoid")
    _add_common(walk, "walk")
    walk.add_argument("--robot", default=None, help="robot YAML or bundled robot name")
    walk.add_argument("--push-force", type=float, default=None, help="torso push [N]")
    walk.add_argument("--push-direction", default=None, help="x, y, -x or -y")
    walk.add_argument("--no-observer", action="store_true", help="switch the observer off")
    walk.add_argument("--bisect-push", action="store_true",
                      help="find the largest survived 0.1 s push forward and sideways")
    walk.add_argument("--pipelined", action="store_true", help=PIPELINED_HELP)
    run = sub.add_parser("run", help="whole-body BID running of the humanoid")
    _add_common(run, "run")
    run.add_argument("--speed", type=float, default=None, help="target speed [m/s]")
    run.add_argument("--torque-limits", choices=("off", "model"), default=None,
                     help="off (as in the thesis, the default) or the model's limits")
    run.add_argument("--robot", default=None, help="robot YAML or bundled robot name")
    stand = sub.add_parser("stand", help="standing balance under the whole-body QP")
    stand.add_argument("--duration", type=float, default=10.0, help="simulated time [s]")
    stand.add_argument("--push-force", type=float, default=0.0, help="torso push [N]")
    stand.add_argument("--push-direction", default="x", help="x, y, -x or -y")
    stand.add_argument("--push-duration", type=float, default=0.1, help="push length [s]")
    stand.add_argument("--push-time", type=float, default=1.0, help="push start [s]")
    stand.add_argument("--robot", default="loco_humanoid", help="robot YAML or bundled name")
    stand.add_argument("--out", type=Path, default=None, help="output directory")
    stand.add_argument("--no-html", action="store_true", help="do not write replay.html")
    stand.add_argument("--pipelined", action="store_true", help=PIPELINED_HELP)
    diagram = sub.add_parser("diagram", help="render a system diagram to SVG")
    diagram.add_argument("name", help="walk, stand, pointmass-walk, ...")
    diagram.add_argument("--out", type=Path, default=None, help="SVG file (default diagrams/)")
    sub.add_parser("scenarios", help="list every scenario with a one-line description")
    return parser


def _pointmass_walk(args) -> int:
    from loco_drake.scenarios.output import default_out_dir
    from loco_drake.scenarios.pointmass_walk import make_scenario
    from loco_drake.scenarios.pointmass_walk_run import run_scenario

    overrides = {}
    if args.no_observer:
        overrides["observer"] = False
    if args.duration is not None:
        overrides["duration"] = args.duration
    scenario = make_scenario(args.scenario, **overrides)
    out = args.out or default_out_dir("pointmass-walk", args.scenario)
    metrics = run_scenario(scenario, out, html=not args.no_html)
    _summary(metrics, out)
    return 0


def _walk(args) -> int:
    from loco_drake.scenarios.output import default_out_dir
    from loco_drake.scenarios.walk import make_scenario
    from loco_drake.scenarios.walk_run import largest_survived_push, run_walk

    overrides = {}
    for name in ("duration", "push_force", "push_direction", "robot"):
        if getattr(args, name) is not None:
            overrides[name] = getattr(args, name)
    if args.no_observer:
        overrides["observer"] = False
    if args.pipelined:
        overrides["pipelined_controller"] = True
    scenario = make_scenario(args.scenario, **overrides)
    load_robot_config(scenario.robot)  # a bad robot fails before anything starts
    if args.bisect_push:
        for direction in ("x", "y"):
            force = largest_survived_push(scenario, direction)
            print(f"largest survived {scenario.push_duration:g} s push along {direction}: "
                  f"{force:.0f} N")
        return 0
    out = args.out or default_out_dir("walk", args.scenario)
    _summary(run_walk(scenario, out, html=not args.no_html), out)
    return 0


def _run(args) -> int:
    from loco_drake.scenarios.output import default_out_dir
    from loco_drake.scenarios.run import make_scenario
    from loco_drake.scenarios.run_run import run_run

    overrides = {}
    for name in ("duration", "speed", "torque_limits", "robot"):
        if getattr(args, name) is not None:
            overrides[name] = getattr(args, name)
    scenario = make_scenario(args.scenario, **overrides)
    out = args.out or default_out_dir("run", args.scenario)
    _summary(run_run(scenario, out, html=not args.no_html), out)
    return 0


def _stand(args) -> int:
    from loco_drake.scenarios.output import default_out_dir
    from loco_drake.scenarios.stand import StandScenario
    from loco_drake.scenarios.stand_run import run_stand

    scenario = StandScenario(duration=args.duration, push_force=args.push_force,
                             push_direction=args.push_direction,
                             push_duration=args.push_duration, push_time=args.push_time,
                             robot=args.robot, pipelined_controller=args.pipelined)
    load_robot_config(scenario.robot)  # a bad robot fails before anything starts
    out = args.out or default_out_dir("stand", "push" if args.push_force > 0 else "still")
    _summary(run_stand(scenario, out, html=not args.no_html), out)
    return 0


def _pointmass_run(args) -> int:
    from loco_drake.scenarios.output import default_out_dir
    from loco_drake.scenarios.pointmass_run import make_scenario
    from loco_drake.scenarios.pointmass_run_run import run_scenario

    overrides = {}
    if args.duration is not None:
        overrides["duration"] = args.duration
    if args.lateral_force is not None:
        overrides["lateral_force"] = args.lateral_force
    scenario = make_scenario(args.scenario, **overrides)
    out = args.out or default_out_dir("pointmass-run", args.scenario)
    _summary(run_scenario(scenario, out, html=not args.no_html), out)
    return 0


def _summary(metrics: dict, out: Path) -> None:
    keys = ("fell", "steps_completed", "dcm_error_rms_m", "foothold_error_max_m",
            "foothold_error_final_m", "final_pelvis_error_m", "com_error_end_m",
            "apex_error_max_m", "max_down_force_n", "speed_steady_mps", "flight_fraction",
            "realtime_factor")
    text = ", ".join(f"{k}={_fmt(metrics[k])}" for k in keys if k in metrics)
    if "qp" in metrics:
        text += f", qp.failures={metrics['qp']['failures']}"
    print(f"{metrics['command']} {metrics['scenario']}: {text}")
    print(f"wrote {out}/metrics.json")


def _fmt(value) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def _diagram(args) -> int:
    from loco_drake.scenarios.diagrams import write_diagram_svg

    path = write_diagram_svg(args.name, args.out)
    print(f"wrote {path}")
    return 0


def _scenarios(args) -> int:
    from loco_drake.scenarios import pointmass_run, pointmass_walk, run, walk

    for name, (_, description) in walk.SCENARIOS.items():
        print(f"walk --scenario {name:<16} {description}")
    for name, (_, description) in run.SCENARIOS.items():
        print(f"run --scenario {name:<17} {description}")
    print("stand [--push-force N ...]          standing balance, optional torso push")
    for name, (_, description) in pointmass_walk.SCENARIOS.items():
        print(f"pointmass walk --scenario {name:<6} {description}")
    for name, (_, description) in pointmass_run.SCENARIOS.items():
        print(f"pointmass run --scenario {name:<16} {description}")
    return 0


def main(argv=None) -> int:
    """Entry point of ``loco-drake``; returns the exit code."""
    args = build_parser().parse_args(argv)
    handlers = {"diagram": _diagram, "scenarios": _scenarios, "walk": _walk, "stand": _stand,
                "run": _run}
    try:
        if args.command == "pointmass":
            return _pointmass_walk(args) if args.gait == "walk" else _pointmass_run(args)
        return handlers[args.command](args)
    except LocoDrakeError as exc:
        print(f"loco-drake: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
