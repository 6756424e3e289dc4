"""The ``loco-drake`` command line.

Each simulating subcommand picks a registered experiment (:mod:`loco_drake.experiments`),
makes its config from a preset (``--scenario``) or a user's YAML file (``--config``), applies
the options and calls :func:`~loco_drake.experiments.run_experiment`. Exit codes: 0 the
simulation ran to its end (a fall is in the metrics), 1 it failed (one line; ``metrics.json``
records ``completed: false``), 2 bad input (one line ``loco-drake: error: ...``), 130 SIGINT.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from pathlib import Path

from loco_drake.errors import LocoDrakeError

#: Set to 1 to see the traceback of an unexpected error.
DEBUG_VARIABLE = "LOCO_DRAKE_DEBUG"


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line and exit 2."""

    def error(self, message):
        self.exit(2, f"loco-drake: error: {message}\n")


PIPELINED_HELP = ("compute the whole-body QP in a second process (uses a second CPU"
                  " core; one control period more latency): the default with 2 or more"
                  " cores")
SYNCHRONOUS_HELP = ("compute the whole-body QP in the simulation's process, the torques"
                    " acting from the next plant step (the default with one core)")

#: Per simulating command: its experiment, output folder and options. An option is
#: ``(flags, argparse keywords, config field path, value)``; ``value`` None takes the
#: parsed value, anything else is the value a flag sets.
COMMANDS = {
    "walk": ("walk", "walk", [
        (("--robot",), {"help": "robot YAML or bundled robot name"}, "robot", None),
        (("--push-force",), {"type": float, "help": "pelvis push [N]"}, "push.force", None),
        (("--push-direction",), {"help": "x, y, -x or -y"}, "push.direction", None),
        (("--no-observer",), {"action": "store_true", "help": "switch the observer off"},
         "observer.enabled", False),
        (("--pipelined",), {"action": "store_true", "help": PIPELINED_HELP},
         "pipelined_controller", True),
        (("--synchronous",), {"action": "store_true", "help": SYNCHRONOUS_HELP},
         "pipelined_controller", False),
    ]),
    "run": ("run", "run", [
        (("--speed",), {"type": float, "help": "target speed [m/s]"}, "joystick.speed", None),
        (("--torque-limits",), {"choices": ("off", "model"),
                                "help": "off (as in the thesis, the default) or the model's "
                                        "(the gait design is then torque_limited_gait)"},
         "torque_limits", None),
        (("--robot",), {"help": "robot YAML or bundled robot name"}, "robot", None),
        (("--pipelined",), {"action": "store_true", "help": PIPELINED_HELP},
         "pipelined_controller", True),
        (("--synchronous",), {"action": "store_true", "help": SYNCHRONOUS_HELP},
         "pipelined_controller", False),
    ]),
    "stand": ("stand", "stand", [
        (("--push-force",), {"type": float, "help": "torso push [N]"}, "push.force", None),
        (("--push-direction",), {"help": "x, y, -x or -y"}, "push.direction", None),
        (("--push-duration",), {"type": float, "help": "push length [s]"}, "push.duration",
         None),
        (("--push-time",), {"type": float, "help": "push start [s]"}, "push.start", None),
        (("--robot",), {"help": "robot YAML or bundled robot name"}, "robot", None),
        (("--pipelined",), {"action": "store_true", "help": PIPELINED_HELP},
         "pipelined_controller", True),
        (("--synchronous",), {"action": "store_true", "help": SYNCHRONOUS_HELP},
         "pipelined_controller", False),
    ]),
    "pointmass walk": ("pointmass-walk", "pointmass-walk", [
        (("--no-observer",), {"action": "store_true",
                              "help": "switch the disturbance observer (and leaning) off"},
         "observer", False),
    ]),
    "pointmass run": ("pointmass-run", "pointmass-run", [
        (("--lateral-force",), {"type": float,
                                "help": "lateral perturbation [N] of the stepping stones"},
         "lateral_force", None),
    ]),
}


def _add_simulation(p, command: str, out_dir: str, options, live: bool, bisect: bool) -> None:
    p.add_argument("--scenario", default=None,
                   help="preset name (see `loco-drake scenarios`)")
    p.add_argument("--config", type=Path, default=None,
                   help="a scenario YAML file of your own (fields onto the defaults)")
    p.add_argument("--duration", type=float, default=None, help="simulated time [s]")
    p.add_argument("--out", type=Path, default=None,
                   help=f"output directory (default out/{out_dir}/<scenario>/)")
    p.add_argument("--no-html", action="store_true", help="do not write replay.html")
    if live:
        p.add_argument("--meshcat", action="store_true",
                       help="show the run live in Meshcat (its address is printed)")
    if bisect:
        p.add_argument("--bisect-push", action="store_true",
                       help="find the largest survived push forward and sideways")
    # --pipelined / --synchronous (argparse cannot format an empty group: only with them)
    modes = (p.add_mutually_exclusive_group()
             if any(o[2] == "pipelined_controller" for o in options) else None)
    for flags, kwargs, field, value in options:
        group = modes if field == "pipelined_controller" else p
        if kwargs.get("action") != "store_true":
            kwargs = {"metavar": "SET_" + field.replace(".", "__").upper(), **kwargs}
        group.add_argument(*flags, dest=_dest(field, flags), default=None, **kwargs)
    p.set_defaults(command_key=command)


def _dest(field: str, flags) -> str:
    """The parsed attribute of one option (one per flag: two flags may set one field)."""
    return "set_" + field.replace(".", "__") + "__" + flags[0].lstrip("-").replace("-", "_")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="loco-drake", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    pm = sub.add_parser("pointmass", help="reduced-model (point-mass biped) simulations")
    pm_sub = pm.add_subparsers(dest="gait", required=True, parser_class=_Parser)
    helps = {"walk": "whole-body DCM walking of the humanoid",
             "run": "whole-body BID running of the humanoid",
             "stand": "standing balance under the whole-body QP",
             "pointmass walk": "DCM walking of a point mass on point feet (§5.4.1)",
             "pointmass run": "BID running of a point mass on point feet (§6.8.1)"}
    for command, (_, out_dir, options) in COMMANDS.items():
        parent, name = (pm_sub, command.split()[1]) if command.startswith("pointmass") \
            else (sub, command)
        p = parent.add_parser(name, help=helps[command])
        _add_simulation(p, command, out_dir, options, live=not command.startswith("pointmass"),
                        bisect=command in ("walk", "stand"))
    diagram = sub.add_parser("diagram", help="render a system diagram to SVG")
    diagram.add_argument("name", help="walk, run, stand, pointmass-walk, pointmass-run")
    diagram.add_argument("--out", type=Path, default=None, help="SVG file (default diagrams/)")
    sub.add_parser("scenarios", help="list every scenario with a one-line description")
    robot = sub.add_parser("robot", help="inspect a robot config and its model")
    robot_sub = robot.add_subparsers(dest="robot_command", required=True, parser_class=_Parser)
    check = robot_sub.add_parser("check", help="load a robot, report its figures and "
                                 "every problem with its fix (exit 1 when there is one)")
    check.add_argument("robot", help="bundled robot name or robot YAML path")
    from loco_drake.campaigns.command import add_campaign_parser

    add_campaign_parser(sub, _Parser)
    return parser


def _settings(args, options) -> dict:
    settings = {}
    for flags, _, field, value in options:
        parsed = getattr(args, _dest(field, flags))
        if parsed is None or parsed is False:
            continue
        settings[field] = parsed if value is None else value
    if args.duration is not None:
        settings["duration"] = args.duration
    return settings


def _config(experiment, args, settings: dict):
    from loco_drake.experiments.config import apply_settings

    if args.config is not None:
        if args.scenario is not None:
            raise LocoDrakeError("--config and --scenario exclude each other")
        config = experiment.load_config(args.config)
    else:
        preset = args.scenario
        if preset is None and experiment.name == "stand" and settings.get("push.force"):
            preset = "push"
        config = experiment.make_config(preset)
    return apply_settings(config, settings)


def _simulate(args) -> int:
    from loco_drake.experiments import get_experiment, run_experiment
    from loco_drake.experiments.output import check_output_dir, default_out_dir

    name, out_dir, options = COMMANDS[args.command_key]
    experiment = get_experiment(name)
    config = _config(experiment, args, _settings(args, options))
    if getattr(args, "bisect_push", False):
        return _bisect(experiment, config)
    out = check_output_dir(args.out or default_out_dir(out_dir, config.name))
    meshcat = None
    if getattr(args, "meshcat", False):
        from pydrake.geometry import Meshcat

        meshcat = Meshcat()
        print(f"Meshcat: {meshcat.web_url()}", file=sys.stderr)
    result = run_experiment(experiment, config, out, html=not args.no_html, meshcat=meshcat)
    _summary(result.metrics, out)
    if not result.completed:
        print(f"loco-drake: simulation failed at t={result.failure_time_s:.4g} s: "
              f"{result.failure.split('. ')[0]}", file=sys.stderr)
        return 1
    return 0


def _bisect(experiment, config) -> int:
    import dataclasses

    for direction in ("x", "y"):
        pushed = dataclasses.replace(config, push=dataclasses.replace(config.push,
                                                                      direction=direction))
        found = experiment.largest_survived_push(pushed)
        print(f"largest survived {config.push.duration:g} s push along {direction}: "
              f"{found.survived or 0.0:.0f} N ({len(found.trials)} runs)")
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
    from loco_drake.experiments.diagrams import write_diagram_svg

    print(f"wrote {write_diagram_svg(args.name, args.out)}")
    return 0


def _scenarios(args) -> int:
    from loco_drake.experiments import experiment_names, get_experiment

    rows = []
    for name in experiment_names():
        experiment = get_experiment(name)
        command = experiment.name.replace("-", " ")
        rows += [(f"{command} --scenario {preset}", description)
                 for preset, description in experiment.descriptions().items()]
    width = max(len(label) for label, _ in rows)
    for label, description in rows:
        print(f"{label:<{width}}  {description}")
    return 0


def _robot_check(args) -> int:
    from loco_drake.robots.check import check_robot, format_report

    report = check_robot(args.robot)
    print("\n".join(format_report(report)))
    return 1 if report.problems else 0


def main(argv=None) -> int:
    """Entry point of ``loco-drake``; returns the exit code."""
    signal.signal(signal.SIGINT, signal.default_int_handler)  # also when started ignoring it
    try:
        args = build_parser().parse_args(argv)
        if args.command == "diagram":
            return _diagram(args)
        if args.command == "scenarios":
            return _scenarios(args)
        if args.command == "robot":
            return _robot_check(args)
        if args.command == "campaign":
            from loco_drake.campaigns.command import run_campaign

            return run_campaign(args)
        return _simulate(args)
    except LocoDrakeError as exc:
        print(f"loco-drake: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # one line; the traceback on request
        if os.environ.get(DEBUG_VARIABLE):
            raise
        text = " ".join(str(exc).split())
        print(f"loco-drake: internal error: {type(exc).__name__}: {text} "
              f"(set {DEBUG_VARIABLE}=1 for the traceback)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
