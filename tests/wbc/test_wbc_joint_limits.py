"""ACA rows (3.9)-(3.13) in the QP keep a joint driven at its limit inside it, closed loop."""

import numpy as np
from pydrake.systems.analysis import Simulator

from loco_drake.experiments.stand.diagram import MakeStandDiagram
from loco_drake.experiments.stand.scenario import StandScenario
from loco_drake.wbc.config import WbcConfig


def _elbow_run(joint_limits: bool, duration: float = 0.8):
    """Stand with the left elbow's posture reference 0.8 rad beyond its lower limit (0) and
    the simulated plant's own joint limits removed; return (elbow angles, lower, kernel)."""
    scenario = StandScenario(duration=duration, sim_joint_limits=False,
                             wbc=WbcConfig(joint_limits=joint_limits),
                             pipelined_controller=False)  # the kernel is changed in place
    built = MakeStandDiagram(scenario)
    kernel = built.controller.kernel
    m = kernel.model
    j = m.joint_names.index("left_elbow")
    kernel.posture_reference[j] = m.q_lower[j] - 0.8
    simulator = Simulator(built.diagram)
    simulator.Initialize()
    simulator.AdvanceTo(duration)
    state = built.logs["state"].FindLog(simulator.get_context()).data()
    velocities = state[m.num_positions + m.v_index[j]]
    return state[m.q_index[j]], velocities, m.q_lower[j], m.v_max[j], kernel


def test_aca_keeps_the_elbow_inside_its_limit():
    """With ACA rows the elbow approaches its lower limit but never crosses it (1e-4 rad)
    and never exceeds its speed limit; the QP never fails."""
    q, qd, lower, v_max, kernel = _elbow_run(True)
    assert q.min() >= lower - 1e-4
    assert q.min() < lower + 0.05  # it is driven to the limit
    assert np.abs(qd).max() <= v_max + 1e-6
    assert kernel.failures == 0


def test_without_aca_the_elbow_crosses_its_limit():
    """Control experiment: without the ACA rows the same posture task drives the elbow well
    past its limit (so the test above can fail)."""
    q, _, lower, _, _ = _elbow_run(False, duration=0.5)
    assert q.min() < lower - 0.2
