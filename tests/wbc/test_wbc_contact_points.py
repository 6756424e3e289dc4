"""The QP takes any number of sole contact points from the robot config."""

import dataclasses

import numpy as np
from wbc_helpers import weight_force

from loco_drake.robots.config import load_robot_config
from loco_drake.wbc.controller import WholeBodyControl
from loco_drake.wbc.inputs import ControllerInputs


def test_eight_contact_points_per_foot_hold_the_weight():
    """With the 4 corners plus the 4 edge midpoints per foot the layout has 8 × 4 pyramid
    edges per foot; standing, the optimal forces are non-negative and carry the weight."""
    robot = load_robot_config("loco_humanoid")
    c = np.asarray(robot.sole_corners)
    mids = [(c[0] + c[1]) / 2, (c[2] + c[3]) / 2, (c[0] + c[2]) / 2, (c[1] + c[3]) / 2]
    eight = dataclasses.replace(robot, sole_corners=np.vstack([c, mids]).tolist())
    wbc = WholeBodyControl(eight)
    assert wbc.layout.num_forces == 2 * 8 * 4
    m = wbc.model
    solution = wbc.compute(ControllerInputs(m.q_nominal, np.zeros(m.num_velocities), (True, True),
                                            weight_force(wbc)))
    assert solution.success
    assert np.all(solution.forces >= -1e-9)
    assert np.all(np.abs(solution.torques) <= m.torque_limits + 1e-9)
    total_fz = solution.foot_wrenches[0, 5] + solution.foot_wrenches[1, 5]
    np.testing.assert_allclose(total_fz, m.mass * m.gravity, rtol=0.02)
