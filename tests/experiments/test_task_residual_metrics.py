"""The QP task-residual summary of the whole-body experiments' metrics."""

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.experiments.metrics import TASK_RESIDUAL_KEYS, task_residual_metrics
from loco_drake.wbc.controller import NO_RESIDUAL


def test_tasks_count_where_they_apply_and_failed_ticks_are_left_out():
    """CoM wrench residuals only with a foot down, each foot's residual as stance or swing by
    its own flag, torso and posture always; failed QPs (NO_RESIDUAL) and masked samples
    out."""
    residuals = np.array([
        # torque, force, left, right, torso, posture
        [1.0, 10.0, 0.1, 5.0, 2.0, 3.0],  # left stance, right swing
        [3.0, 30.0, 7.0, 0.3, 4.0, 5.0],  # right stance, left swing
        [900.0, 0.0, 9.0, 11.0, 6.0, 7.0],  # flight: no contact force can meet the CoM tasks
        [NO_RESIDUAL] * 6,  # a failed QP
        [50.0, 500.0, 50.0, 50.0, 50.0, 50.0],  # after the fall (masked)
    ])
    contact = np.array([[1, 0], [0, 1], [0, 0], [1, 1], [1, 1]])
    keep = np.array([True, True, True, True, False])
    out = task_residual_metrics(residuals, contact, keep)
    assert set(out) == set(TASK_RESIDUAL_KEYS)
    assert out["com_torque_Nm"]["median"] == pytest.approx(2.0)
    assert out["com_force_N"]["median"] == pytest.approx(20.0)
    assert out["stance_foot_mps2"]["median"] == pytest.approx(0.2)  # 0.1, 0.3
    assert out["swing_foot_mps2"]["median"] == pytest.approx(8.0)  # 5, 7, 9, 11
    assert out["torso_radps2"]["median"] == pytest.approx(4.0)  # 2, 4, 6
    assert out["posture_rms_radps2"]["p95"] == pytest.approx(np.percentile([3, 5, 7], 95))


def test_standing_has_no_swing_foot_and_bad_shapes_are_named():
    out = task_residual_metrics(np.ones((4, 6)), np.ones((4, 2)))
    assert out["swing_foot_mps2"] == {"median": None, "p95": None}
    assert out["stance_foot_mps2"]["median"] == 1.0
    with pytest.raises(ConfigError, match="residuals has shape"):
        task_residual_metrics(np.ones((4, 5)), np.ones((4, 2)))
    with pytest.raises(ConfigError, match="contact has shape"):
        task_residual_metrics(np.ones((4, 6)), np.ones((3, 2)))
