"""A humanoid written the way published models are (imported as a top-level module): the
bundled generator's URDF without arms, changed to carry what Drake or loco-drake refused
before: a ``package://`` model, an STL collision mesh, ``<mimic>`` on a fixed joint, a box
foot without contact points, no sole frames and no transmissions."""

import xml.etree.ElementTree as ET
from pathlib import Path

import yaml

from loco_drake.robots.config import load_robot_config
from loco_drake.robots.humanoid_urdf import (
    ANKLE_HEIGHT,
    FOOT_FORWARD,
    FOOT_LENGTH,
    FOOT_WIDTH,
    make_humanoid_urdf,
)

PACKAGE = "synthetic_humanoid"
FOOT_BOX_THICKNESS = 0.03


def write_published_urdf(folder: Path) -> Path:
    """``folder/synthetic_humanoid/urdf/robot.urdf`` in a package (its package.xml)."""
    root = ET.fromstring(make_humanoid_urdf(with_arms=False))
    for transmission in root.findall("transmission"):
        root.remove(transmission)
    for name in ("left_sole", "right_sole"):
        root.remove(next(link for link in root.findall("link") if link.get("name") == name))
        root.remove(next(j for j in root.findall("joint") if j.get("name") == f"{name}_joint"))
        for group in root:
            for member in [m for m in group if m.get("link") == name]:
                group.remove(member)
    for link in root.findall("link"):
        if link.get("name") in ("left_foot", "right_foot"):
            for collision in link.findall("collision"):
                link.remove(collision)
            collision = ET.SubElement(link, "collision")
            z = -ANKLE_HEIGHT + FOOT_BOX_THICKNESS / 2
            ET.SubElement(collision, "origin", xyz=f"{FOOT_FORWARD} 0 {z}", rpy="0 0 0")
            ET.SubElement(ET.SubElement(collision, "geometry"), "box",
                          size=f"{FOOT_LENGTH} {FOOT_WIDTH} {FOOT_BOX_THICKNESS}")
        if link.get("name") == "torso":
            collision = ET.SubElement(link, "collision")
            ET.SubElement(ET.SubElement(collision, "geometry"), "mesh",
                          filename=f"package://{PACKAGE}/meshes/torso_collision.STL")
    camera = ET.SubElement(root, "link", name="camera")
    joint = ET.SubElement(root, "joint", name="camera_joint", type="fixed")
    ET.SubElement(joint, "parent", link="torso")
    ET.SubElement(joint, "child", link="camera")
    ET.SubElement(joint, "mimic", joint="waist_yaw", multiplier="1", offset="0")
    assert camera is not None
    package = folder / PACKAGE
    (package / "urdf").mkdir(parents=True)
    (package / "package.xml").write_text(
        f'<?xml version="1.0"?>\n<package format="2"><name>{PACKAGE}</name>'
        '<version>1.0.0</version><description>test</description>'
        '<maintainer email="a@b.c">t</maintainer><license>BSD</license></package>\n')
    path = package / "urdf" / "robot.urdf"
    path.write_text(ET.tostring(root, encoding="unicode"))
    return path


def write_published_robot(folder: Path, **fields) -> Path:
    """A robot YAML for :func:`write_published_urdf` (``fields`` replace its entries):
    the model by ``package://``, the sole corners from the foot box, sole frames added,
    sole spheres, every joint actuated."""
    write_published_urdf(folder)
    bundled = load_robot_config("loco_humanoid_no_arms")
    document = {
        "name": "synthetic", "model_file": f"package://{PACKAGE}/urdf/robot.urdf",
        "package_paths": [str(folder)], "pelvis_body": "pelvis", "torso_body": "torso",
        "left_foot_body": "left_foot", "right_foot_body": "right_foot",
        "left_sole_frame": "left_sole", "right_sole_frame": "right_sole",
        "sole_corners": [], "add_sole_frames": True, "contact": "sole_spheres",
        "sole_sphere_radius": 0.01, "actuation": "all_joints",
        "nominal_posture": dict(bundled.nominal_posture), "friction": bundled.friction,
        "leg_length": bundled.leg_length, "joint_roles": dict(bundled.joint_roles),
    }
    document.update(fields)
    path = folder / "synthetic.yaml"
    path.write_text(yaml.safe_dump(document))
    return path
