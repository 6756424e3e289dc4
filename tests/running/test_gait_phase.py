"""The running gait's phases: touch-down and take-off rule (thesis §6.3)."""

from loco_drake.running.gait_phase import FLIGHT, STANCE, GaitState, running_gait_transition


def test_gait_touches_down_only_below_touchdown_height_and_descending():
    """Flight → stance needs z ≤ z_TD and ż < 0; the stance index and start time follow."""
    flight = GaitState(FLIGHT, 1.0, 3)
    assert running_gait_transition(flight, 1.2, 0.91, -1.0, 0.9, 0.25) == flight  # above
    assert running_gait_transition(flight, 1.2, 0.89, 0.5, 0.9, 0.25) == flight  # rising
    new = running_gait_transition(flight, 1.2, 0.9, -1.0, 0.9, 0.25)
    assert new == GaitState(STANCE, 1.2, 4) and new.stance_index == 3
    assert flight.stance_index == 3


def test_gait_takes_off_when_the_stance_time_is_over():
    """Stance → flight exactly at the tick that reaches T_s, not before."""
    stance = GaitState(STANCE, 2.0, 5)
    assert running_gait_transition(stance, 2.249, 0.5, 1.0, 0.9, 0.25) == stance
    assert running_gait_transition(stance, 2.25, 0.5, 1.0, 0.9, 0.25) == GaitState(FLIGHT, 2.25, 5)
    assert GaitState.from_vector(stance.vector()) == stance
