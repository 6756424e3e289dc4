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


def test_torso_push_acts_in_its_interval_and_a_null_push_is_constant():
    """A TorsoPush applies its force on [start, start + duration) only; a push that never
    acts (zero force or zero duration) gives no spatial force and a zero push_force at any
    time, computed once (its outputs depend on nothing)."""
    from loco_drake.systems.torso_push import TorsoPush

    plant = MultibodyPlant(0.0)
    robot = load_robot_config("loco_humanoid")
    AddHumanoid(plant, robot)
    plant.Finalize()
    body = plant.GetBodyByName(robot.torso_body)
    push = TorsoPush(body, [0.0, 80.0, 0.0], start=1.0, duration=0.5, point=(0.0, 0.0, 0.2))
    context = push.CreateDefaultContext()
    for t, acting in ((0.5, False), (1.0, True), (1.4, True), (1.5, False)):
        context.SetTime(t)
        np.testing.assert_allclose(push.GetOutputPort("push_force").Eval(context),
                                   [0.0, 80.0, 0.0] if acting else [0.0, 0.0, 0.0])
        applied = push.GetOutputPort("applied_spatial_force").Eval(context)
        assert len(applied) == (1 if acting else 0)
        if acting:
            np.testing.assert_allclose(applied[0].F_Bq_W.translational(), [0.0, 80.0, 0.0])
            np.testing.assert_allclose(applied[0].p_BoBq_B, [0.0, 0.0, 0.2])
    for null in (TorsoPush(body, [0.0, 0.0, 0.0], 1.0, 0.5),
                 TorsoPush(body, [0.0, 80.0, 0.0], 1.0, 0.0)):
        context = null.CreateDefaultContext()
        for t in (0.0, 1.2, 5.0):
            context.SetTime(t)
            np.testing.assert_allclose(null.GetOutputPort("push_force").Eval(context), 0.0)
            assert null.GetOutputPort("applied_spatial_force").Eval(context) == []
