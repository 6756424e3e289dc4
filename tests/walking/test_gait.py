"""Tests of the whole-body gait phases (loco_drake.walking.gait)."""

import math

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.walking.footsteps import LEFT, RIGHT, FootstepPlan
from loco_drake.walking.gait import (
    DOUBLE,
    SINGLE,
    check_gait_plan,
    contact_state,
    foothold_indices,
    gait_phase,
    liftoff_time,
    swing_progress,
    swing_side,
    touchdown_time,
)


def _plan(num_steps=6, step_time=0.8, t_ds=0.2, start=0.5):
    sides = tuple(LEFT if k % 2 == 0 else RIGHT for k in range(num_steps))
    xy = [[0.3 * max(k - 1, 0), 0.1 if s == LEFT else -0.1, 0.0] for k, s in enumerate(sides)]
    return FootstepPlan(np.array(xy), sides, step_time, double_support_time=t_ds,
                        start_time=start)


def test_phase_sequence_and_contacts():
    """Initial DS, then per step DS → SS with the foot of k-1 swinging, final DS forever."""
    plan = _plan()
    g = gait_phase(plan, 0.0)  # before start_time
    assert (g.step_index, g.phase, g.contact) == (0, DOUBLE, (True, True))
    g = gait_phase(plan, 0.5 + 0.79)
    assert (g.step_index, g.phase, g.contact) == (0, DOUBLE, (True, True))
    # step 1 (right stance): DS for 0.2 s, then the left foot swings from foothold 0 to 2.
    g = gait_phase(plan, 0.5 + 0.8 + 0.1)
    assert (g.step_index, g.phase, g.stance_side) == (1, DOUBLE, RIGHT)
    assert g.time_in_phase == pytest.approx(0.1, abs=1e-12)
    g = gait_phase(plan, 0.5 + 0.8 + 0.5)
    assert (g.phase, g.contact, g.swing_side) == (SINGLE, (False, True), LEFT)
    assert (g.swing_from, g.swing_to) == (0, 2)
    assert g.swing_progress == pytest.approx(0.3 / 0.6, abs=1e-12)
    # final step K-1 = 5 starts at 0.5 + 5 * 0.8 and never ends
    g = gait_phase(plan, 100.0)
    assert (g.step_index, g.phase, g.contact) == (5, DOUBLE, (True, True))
    assert math.isinf(g.phase_duration)


def test_swing_progress_spans_unit_interval_between_liftoff_and_touchdown():
    """s goes 0 → 1 linearly from lift-off to touch-down; the swing foot leaves contact."""
    plan = _plan()
    for k in range(1, plan.num_steps - 1):
        t0, t1 = liftoff_time(plan, k), touchdown_time(plan, k)
        assert t1 - t0 == pytest.approx(0.6)
        ts = np.linspace(t0 + 1e-9, t1 - 1e-9, 7)
        s = [swing_progress(plan, t) for t in ts]
        np.testing.assert_allclose(s, (ts - t0) / 0.6, atol=1e-8)
        side = swing_side(plan, 0.5 * (t0 + t1))
        assert side == plan.sides[k - 1]
        c = contact_state(plan, 0.5 * (t0 + t1))
        assert c.tolist() == ([0.0, 1.0] if side == LEFT else [1.0, 0.0])


def test_foothold_indices_follow_the_feet():
    """Each foot maps to the foothold it stands on; the swing foot to its lift-off foothold."""
    plan = _plan()
    assert foothold_indices(plan, 0.0) == {LEFT: 0, RIGHT: 1}
    t_mid_swing_step2 = plan.step_start(2) + 0.5
    assert foothold_indices(plan, t_mid_swing_step2) == {LEFT: 2, RIGHT: 1}
    assert foothold_indices(plan, 1e3) == {RIGHT: 5, LEFT: 4}


def test_plan_checks():
    """Repeated sides and zero double support are rejected with the offending value."""
    with pytest.raises(ConfigError, match="double_support_time=0.0"):
        check_gait_plan(_plan(t_ds=0.0))
    bad = FootstepPlan(np.zeros((3, 3)), (LEFT, RIGHT, RIGHT), 0.8, double_support_time=0.2)
    with pytest.raises(ConfigError, match=r"sides\[2\]='right'"):
        gait_phase(bad, 0.0)


def test_swing_step_agrees_with_gait_phase():
    """swing_step is gait_phase's step index in single support and -1 otherwise, on a grid
    that crosses every phase boundary."""
    from loco_drake.walking.footstep_generation import straight_walk
    from loco_drake.walking.gait import gait_phase, swing_step

    plan = straight_walk(num_steps=6, step_length=0.25, step_time=0.6,
                         double_support_time=0.15)
    for t in np.arange(-0.1, plan.end_time + 0.5, 0.005):
        g = gait_phase(plan, t)
        assert swing_step(plan, t) == (g.step_index if g.is_single_support else -1)


def test_contact_flags_agree_with_contact_state():
    """contact_flags equals contact_state (from gait_phase) across every phase boundary."""
    from loco_drake.walking.footstep_generation import straight_walk
    from loco_drake.walking.gait import contact_flags

    plan = straight_walk(num_steps=6, step_length=0.25, step_time=0.6,
                         double_support_time=0.15)
    for t in np.arange(-0.1, plan.end_time + 0.5, 0.005):
        assert contact_flags(plan, t) == contact_state(plan, t).tolist()
