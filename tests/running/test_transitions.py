"""Walk → run → walk: the gait-mode rule, the walk-out footholds, the mode switch system."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from loco_drake.errors import ConfigError
from loco_drake.running.gait_phase import FLIGHT, HOLD, STANCE, GaitState, running_gait_transition
from loco_drake.running.transitions import (
    RUN,
    WALK_IN,
    WALK_OUT,
    next_gait_mode,
    walk_out_footholds,
)
from loco_drake.systems.gait_mode_switch import SIGNALS, GaitModeSwitch


def test_modes_advance_at_launch_and_handover_and_never_return():
    assert next_gait_mode(WALK_IN, 1.0, 2.0, math.nan) == WALK_IN
    assert next_gait_mode(WALK_IN, 2.0, 2.0, math.nan) == RUN
    assert next_gait_mode(RUN, 9.0, 2.0, math.nan) == RUN
    assert next_gait_mode(RUN, 9.0, 2.0, 9.0, lag=0.003) == RUN
    assert next_gait_mode(RUN, 9.003, 2.0, 9.0, lag=0.003) == WALK_OUT
    assert next_gait_mode(WALK_OUT, 0.0, 2.0, math.nan) == WALK_OUT
    with pytest.raises(ConfigError, match="mode=3"):
        next_gait_mode(3, 0.0, 1.0, math.nan)


def test_running_gait_launches_from_hold_and_holds_when_disabled():
    """A held gait stays held while disabled; enabling it starts a stance now (the launch,
    one more touch-down); disabling a running gait holds it, touch-downs kept."""
    held = GaitState(HOLD, 0.0, 0)
    assert running_gait_transition(held, 1.0, 0.9, 0.0, 0.95, 0.2, enabled=False) == held
    launched = running_gait_transition(held, 1.0, 0.8, 0.0, 0.95, 0.2, enabled=True)
    assert launched == GaitState(STANCE, 1.0, 1)
    assert launched.stance_index == 0
    flight = GaitState(FLIGHT, 2.0, 5)
    assert running_gait_transition(flight, 2.1, 1.0, 0.5, 0.9, 0.2, enabled=False) == \
        GaitState(HOLD, 2.1, 5)


def test_touchdown_can_wait_for_the_landing_sole():
    """With the landing sole's height the CoM condition alone no longer starts a stance:
    the sole must be down (within the contact height), or the CoM the late drop below
    z_TD; without it (None) the thesis' CoM rule holds."""
    flight = GaitState(FLIGHT, 0.0, 2)
    args = (flight, 0.3, 0.89, -1.0, 0.9, 0.2, True)
    assert running_gait_transition(*args) == GaitState(STANCE, 0.3, 3)
    assert running_gait_transition(*args, 0.04, 0.01, 0.05) == flight
    assert running_gait_transition(*args, 0.008, 0.01, 0.05) == GaitState(STANCE, 0.3, 3)
    late = (flight, 0.3, 0.849, -1.0, 0.9, 0.2, True, 0.04, 0.01, 0.05)
    assert running_gait_transition(*late) == GaitState(STANCE, 0.3, 3)


def test_walk_out_steps_onto_the_capture_point_and_ends_side_by_side():
    """The swing foot's next foothold is the stance foot plus the DCM offset grown over the
    swing, e^{T_ss/b}(ξ - r) (5.9), when inside the limits; the stance foot then steps
    beside it; the first row is the swing foot where it is; sides alternate."""
    b, t_ss, width = 0.3, 0.6, 0.2
    stance = np.array([1.0, -0.1, 0.0])
    swing = np.array([0.8, 0.1, 0.07])
    grow = math.exp(t_ss / b)
    dcm = stance[:2] + np.array([0.2, 0.0]) / grow  # captured by a 0.2 m step
    F, sides = walk_out_footholds(-1, stance, swing, dcm, 0.0, width, b, t_ss, 0.4)
    assert sides == ("left", "right", "left", "right")
    np.testing.assert_allclose(F[0], swing)
    np.testing.assert_allclose(F[1], stance)
    np.testing.assert_allclose(F[2], [1.2, 0.1, 0.0], atol=1e-12)
    np.testing.assert_allclose(F[3], [1.2, -0.1, 0.0], atol=1e-12)
    # a far DCM is clamped to the longest step; a DCM across the stance foot cannot make
    # the swing foot cross over (at least half the step width on its own side)
    F, _ = walk_out_footholds(-1, stance, swing, stance[:2] + [1.0, -1.0], 0.0, width, b,
                              t_ss, 0.4)
    assert F[2, 0] == pytest.approx(1.4)
    assert F[2, 1] - stance[1] >= 0.5 * width - 1e-12
    with pytest.raises(ConfigError, match="stance_side"):
        walk_out_footholds(0, stance, swing, dcm, 0.0, width, b, t_ss, 0.4)


def test_mode_switch_passes_the_current_chain_and_switches_running_on_before_launch():
    """Each chain feeds distinct constants; the switch passes walk-in before the launch,
    the run after it, walk-out after the hand-over (plus the lag); the running gait is
    switched on ``lag`` before the launch and off after the hand-over."""
    builder = DiagramBuilder()
    switch = builder.AddSystem(GaitModeSwitch(launch_time=0.05, period=1e-3, lag=3e-3))
    for c, chain in enumerate(("walk_in", "run", "walk_out")):
        for name, size in SIGNALS:
            src = builder.AddSystem(ConstantVectorSource(np.full(size, float(c))))
            builder.Connect(src.get_output_port(), switch.GetInputPort(f"{chain}_{name}"))
    handover = builder.AddSystem(ConstantVectorSource([0.08]))
    builder.Connect(handover.get_output_port(), switch.GetInputPort("handover_time"))
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = switch.GetMyContextFromRoot(sim.get_context())
    seen = []
    for t in (0.0, 0.0475, 0.0525, 0.07, 0.0825, 0.09):
        sim.AdvanceTo(t)
        seen.append((switch.GetOutputPort("foot_references").Eval(ctx)[0],
                     switch.GetOutputPort("running_enabled").Eval(ctx)[0],
                     switch.GetOutputPort("mode").Eval(ctx)[0]))
    assert seen == [(0, 0, 0), (0, 1, 0), (1, 1, 1), (1, 1, 1), (1, 1, 1), (2, 0, 2)]
