"""``loco-drake robot check``: the figures of a robot and each problem with its fix."""

import pytest
from synthetic_robot import write_published_robot

from loco_drake.cli import main
from loco_drake.robots.check import check_robot


def test_the_bundled_humanoid_checks_clean(capsys):
    """The bundled humanoid: 70.4 kg, leg length as measured, 4 contact points per foot,
    22 actuated joints, no passive one, no problem, exit 0."""
    report = check_robot("loco_humanoid")
    assert report.mass == pytest.approx(70.4)
    assert report.leg_length_measured == pytest.approx(report.leg_length_config, abs=1e-6)
    assert report.contact_points == {"left_foot": 4, "right_foot": 4}
    assert len(report.actuated) == 22 and report.passive == [] and report.problems == []
    assert main(["robot", "check", "loco_humanoid"]) == 0
    out = capsys.readouterr().out
    assert "mass 70.4 kg" in out and out.strip().endswith("0 problem(s)")


def test_problems_name_the_element_and_the_fix(tmp_path, capsys):
    """A published model taken in without contact or actuators, with a wrong leg length and
    a missing knee role: each is one problem line with its fix, exit 1."""
    from loco_drake.robots.config import load_robot_config

    roles = dict(load_robot_config("loco_humanoid_no_arms").joint_roles)
    del roles["right_knee"]
    path = write_published_robot(tmp_path, contact="model", actuation="model",
                                 leg_length=0.7, joint_roles=roles,
                                 torque_limits={})
    report = check_robot(str(path))
    problems = "\n".join(report.problems)
    assert "joint_roles: no right_knee: name its joint" in problems
    assert "leg_length=0.7 m, but hip pitch to ankle measures 0.830 m: set leg_length: " \
           "0.830" in problems
    assert "joints have no actuator" in problems and "set actuation: all_joints" in problems
    assert report.passive and report.actuated == []
    assert main(["robot", "check", str(path)]) == 1
    out = capsys.readouterr().out
    assert out.count("  problem: ") == len(report.problems) == 3


def test_an_unloadable_robot_is_one_line_and_exit_2(tmp_path, capsys):
    """A config whose model cannot be found is one error line and exit 2."""
    path = write_published_robot(tmp_path, model_file="package://nowhere/robot.urdf")
    assert main(["robot", "check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "unknown package 'nowhere'" in err
