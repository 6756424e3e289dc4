"""``loco-drake robot check ROBOT``: what loco-drake makes of a robot, and what to fix.

:func:`check_robot` loads the robot as every experiment does (:func:`~.model.AddHumanoid`)
and measures it in its nominal stance: mass, height, leg length, contact points, actuated
and passive joints, CoM above the soles. Each problem is one line naming the element and
the fix (a config that cannot be loaded at all is a :class:`~loco_drake.errors.ConfigError`
of its own).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from loco_drake.robots.config import SIDE_JOINT_ROLES, load_robot_config

#: [m] leg_length may differ this much from the measured hip-pitch-to-ankle distance.
LEG_LENGTH_TOLERANCE = 0.02
#: Leg roles every walking robot needs (hip pitch, knee, ankle pitch).
REQUIRED_LEG_ROLES = ("hip_pitch", "knee", "ankle_pitch")


@dataclass
class RobotReport:
    """What :func:`check_robot` found (lengths [m], mass [kg])."""

    name: str
    model: str
    mass: float
    height: float
    pelvis_height: float
    com_height: float
    com_offset: list[float]
    sole_distance: float
    leg_length_config: float
    leg_length_measured: float | None
    contact_points: dict[str, int]
    actuated: list[str]
    passive: list[str]
    notes: list[str] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)


def check_robot(robot) -> RobotReport:
    """Load ``robot`` (a bundled name or a YAML path) and report on it.

    Raises:
        ConfigError: the config or its model cannot be loaded.
    """
    from pydrake.geometry import SceneGraph
    from pydrake.multibody.plant import MultibodyPlant

    from loco_drake.robots.ingest import passive_joints
    from loco_drake.robots.model import AddHumanoid, actuated_joint_names, nominal_positions

    config = load_robot_config(robot)
    plant = MultibodyPlant(1e-3)
    scene_graph = SceneGraph()
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        instance = AddHumanoid(plant, config)
    plant.Finalize()
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, nominal_positions(plant, config, instance))
    soles = [plant.GetFrameByName(f, instance).CalcPoseInWorld(context).translation()
             for f in config.sole_frames]
    middle = 0.5 * (soles[0] + soles[1])
    com = plant.CalcCenterOfMassPositionInWorld(context, [instance])
    pelvis = plant.GetBodyByName(config.pelvis_body, instance)
    tops = [plant.get_body(b).EvalPoseInWorld(context).translation()[2]
            for b in plant.GetBodyIndices(instance)]
    report = RobotReport(
        name=config.name, model=str(config.model_path),
        mass=float(plant.CalcTotalMass(context, [instance])),
        height=float(max(tops) - middle[2]),
        pelvis_height=float(pelvis.EvalPoseInWorld(context).translation()[2] - middle[2]),
        com_height=float(com[2] - middle[2]), com_offset=(com - middle)[:2].tolist(),
        sole_distance=float(np.linalg.norm((soles[0] - soles[1])[:2])),
        leg_length_config=float(config.leg_length),
        leg_length_measured=_leg_length(plant, config, instance),
        contact_points={foot: len(plant.GetCollisionGeometriesForBody(
            plant.GetBodyByName(foot, instance))) for foot in config.foot_bodies},
        actuated=actuated_joint_names(plant, instance),
        passive=passive_joints(plant, instance),
        notes=[str(w.message)[len(config.where):] for w in caught])
    report.problems = _problems(config, report)
    return report


def _leg_length(plant, config, instance) -> float | None:
    """[m] hip pitch to ankle pitch joint distance of the left leg at q = 0 (roles)."""
    hip, ankle = (config.side_joint("left", r) for r in ("hip_pitch", "ankle_pitch"))
    if hip is None or ankle is None:
        return None
    context = plant.CreateDefaultContext()
    points = [plant.GetJointByName(j, instance).frame_on_child().CalcPoseInWorld(context)
              .translation() for j in (hip, ankle)]
    return float(np.linalg.norm(points[0] - points[1]))


def _problems(config, report: RobotReport) -> list[str]:
    problems = []
    for side in ("left", "right"):
        for role in REQUIRED_LEG_ROLES:
            if config.side_joint(side, role) is None:
                problems.append(f"joint_roles: no {side}_{role}: name its joint (roles: "
                                f"{', '.join(SIDE_JOINT_ROLES)})")
    measured = report.leg_length_measured
    if measured is not None and abs(measured - config.leg_length) > LEG_LENGTH_TOLERANCE:
        problems.append(f"leg_length={config.leg_length:g} m, but hip pitch to ankle "
                        f"measures {measured:.3f} m: set leg_length: {measured:.3f}")
    for foot, count in report.contact_points.items():
        if count == 0:
            problems.append(f"foot {foot!r} has no collision geometry, so it cannot touch "
                            "the ground: set contact: sole_spheres")
    if report.passive:
        problems.append(f"{len(report.passive)} joints have no actuator "
                        f"({', '.join(report.passive[:6])}{', ...' if len(report.passive) > 6 else ''})"
                        ": set actuation: all_joints, or give them SimpleTransmissions")
    corners = config.sole_corners_array
    half = 0.5 * (corners[:, 0].max() - corners[:, 0].min())
    centre = corners[:, 0].mean()
    if abs(report.com_offset[0]) > half:
        problems.append(f"the nominal CoM is {report.com_offset[0]:+.3f} m ahead of the "
                        f"soles' centre, outside the {2 * half:.3f} m long sole (centre "
                        f"{centre:+.3f} m in the foot): change nominal_posture")
    return problems


def format_report(report: RobotReport) -> list[str]:
    """The report as lines for the terminal."""
    measured = "-" if report.leg_length_measured is None else \
        f"{report.leg_length_measured:.3f} m"
    lines = [f"robot {report.name}: {report.model}",
             (f"  mass {report.mass:.1f} kg, height {report.height:.2f} m (soles to the "
              f"highest link origin), pelvis {report.pelvis_height:.3f} m"),
             (f"  leg length {report.leg_length_config:.3f} m (measured hip pitch to ankle "
              f"{measured})"),
             (f"  nominal stance: CoM {report.com_height:.3f} m above the soles, "
              f"{report.com_offset[0]:+.3f} m ahead, {report.com_offset[1]:+.3f} m left of "
              f"their centre; soles {report.sole_distance:.3f} m apart"),
             "  contact points: " + ", ".join(f"{k} {v}" for k, v in
                                             report.contact_points.items()),
             f"  actuated joints ({len(report.actuated)}): {', '.join(report.actuated)}",
             f"  passive joints ({len(report.passive)}): {', '.join(report.passive) or '-'}"]
    lines += [f"  note: {note}" for note in report.notes]
    lines += [f"  problem: {problem}" for problem in report.problems]
    lines.append(f"{len(report.problems)} problem(s)")
    return lines
