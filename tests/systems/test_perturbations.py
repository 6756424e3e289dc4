"""Scheduled body forces: the sum of the intervals, on the plant's spatial-force port."""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from loco_drake.robots.config import load_robot_config
from loco_drake.robots.model import AddHumanoid
from loco_drake.systems.perturbations import BodyForceSchedule, ForceInterval


def test_body_force_schedule_sums_its_intervals():
    plant = MultibodyPlant(0.0)
    robot = load_robot_config("loco_humanoid")
    AddHumanoid(plant, robot)
    plant.Finalize()
    body = plant.GetBodyByName(robot.pelvis_body)
    intervals = [ForceInterval(1.0, 2.0, [10.0, 0.0, -5.0]),
                 ForceInterval(1.5, 3.5, [0.0, 40.0, 0.0], ramp=True)]
    schedule = BodyForceSchedule(body, intervals, point=(0.0, 0.0, 0.1))
    context = schedule.CreateDefaultContext()
    for t in (0.0, 0.99, 1.0, 1.6, 2.0, 2.5, 3.5, 9.0):
        expected = sum(f.value(t) for f in intervals)
        np.testing.assert_allclose(schedule.force_at(t), expected, atol=1e-12)
        context.SetTime(t)
        np.testing.assert_allclose(schedule.GetOutputPort("force").Eval(context), expected,
                                   atol=1e-12)
        applied = schedule.GetOutputPort("applied_spatial_force").Eval(context)
        if not np.any(expected):
            assert applied == []
        else:
            (push,) = applied
            assert push.body_index == body.index()
            np.testing.assert_allclose(push.p_BoBq_B, [0.0, 0.0, 0.1])
            np.testing.assert_allclose(push.F_Bq_W.translational(), expected, atol=1e-12)
            np.testing.assert_allclose(push.F_Bq_W.rotational(), 0.0)
