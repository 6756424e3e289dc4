"""The periodic running gait of the terminal constraint: take-off gains and the response
to a constant perturbation."""

from math import sqrt

import numpy as np
import pytest

from loco_drake.running import plan_bid
from loco_drake.running.bid_params import BidPlannerParams
from loco_drake.running.periodic_gait import (
    periodic_perturbation_response,
    periodic_takeoff_gains,
    periodic_takeoff_perturbation_gain,
)
from loco_drake.running.preview import horizontal_stance_maps, vertical_stance

G = 9.81


def test_periodic_terminal_velocity_is_the_gait_take_off_velocity():
    """With the periodic-gait terminal velocity ``(c_a + c_b) Δ`` for equal steps Δ, the
    touch-down state that the stance maps repeat (a fixed point, found from the affine
    one-stance map) is planned with the free foothold exactly on its target and every
    stance taking off with that same velocity: the terminal constraint does not bias the
    footholds of a periodic gait (it does with ``v = Δ / T_stride``)."""
    params = BidPlannerParams(terminal="periodic")
    c_a, c_b = periodic_takeoff_gains(params)
    d = 1.07
    v_term = (c_a + c_b) * d
    fall = np.sqrt(2 * G * (params.apex_height - params.touchdown_height))

    def plan(state, v):
        x, vx = state
        return plan_bid(
            [x, 0.0, params.touchdown_height],
            [vx, 0.0, -fall],
            "stance",
            0.0,
            [0.0] * 3,
            params.stance_time,
            params.apex_height,
            params.touchdown_height,
            [[0.0, 0.0], [d, 0.0], [2 * d, 0.0]],
            "velocity",
            terminal_velocity=[v, 0.0],
        )

    def one_stance(state, v):  # TD state of stance 1 relative to its target
        p = plan(state, v)
        return np.array([p.touchdown_states[1, 0, 0] - d, p.touchdown_states[1, 1, 0]])

    base = np.array([-0.2, 2.0])
    f0 = one_stance(base, v_term)
    jac = np.column_stack([one_stance(base + dv, v_term) - f0 for dv in np.eye(2)])
    fixed = np.linalg.solve(np.eye(2) - jac, f0 - jac @ base)
    p = plan(fixed, v_term)
    assert p.footholds[1, 0] == pytest.approx(d, abs=1e-9)
    np.testing.assert_allclose(p.takeoff_states[:, 1, 0], v_term, atol=1e-9)
    biased = plan(fixed, d / params.stride_time)  # the mean speed as terminal velocity
    assert abs(biased.footholds[1, 0] - d) > 1e-3


def test_periodic_takeoff_velocity_repeats_under_a_constant_perturbation():
    """The take-off velocity ``c_a Δ_a + c_b Δ_b + c_e e`` of
    :func:`periodic_takeoff_perturbation_gain` belongs to a two-step cycle of the perturbed
    stance maps and flights: propagating its touch-down state over steps Δ_a, Δ_b returns it
    (1e-9) and reproduces the take-off velocity; its touch-down is ``d_e e`` from the one of
    the unperturbed cycle (the lean of :func:`periodic_perturbation_response`)."""
    params = BidPlannerParams(mass=70.0, stance_time=0.15, touchdown_height=0.9, apex_height=0.96)
    fall = sqrt(2.0 * 9.81 * (params.apex_height - params.touchdown_height))
    a, u, _ = vertical_stance(
        params.touchdown_height, -fall, params.stance_time, params.apex_height
    )
    tf = (u + fall) / 9.81
    maps = horizontal_stance_maps(params.touchdown_height, -fall, a, params.stance_time, tf, 0.0)
    S, m, n = (
        np.array(maps.state_map).reshape(2, 2),
        np.array(maps.foot_map),
        np.array(maps.accel_map),
    )
    c_a, c_b = periodic_takeoff_gains(params)
    c_e = periodic_takeoff_perturbation_gain(params)
    step_a, step_b, e = 0.5, 0.45, -2.1
    v_to = c_a * step_a + c_b * step_b + c_e * e  # take-off from the foot before step a

    # touch-down state (relative to its foot) that leaves with v_to: solve the cycle directly
    # by shooting on the touch-down position and velocity
    def cycle(td):
        foot, state, out = 0.0, td.copy(), []
        for step in (step_a, step_b):
            to = S @ state + m * foot + n * e
            out.append(to[1])
            state = np.array([to[0] + tf * to[1] + 0.5 * e * tf * tf, to[1] + e * tf])
            foot += step
        return state - np.array([foot, 0.0]), out

    base = np.zeros(2)
    J = np.column_stack([cycle(base + d)[0] - cycle(base)[0] for d in np.eye(2)])
    td = np.linalg.solve(np.eye(2) - J, cycle(base)[0] - J @ base)
    end, takeoffs = cycle(td)
    np.testing.assert_allclose(end, td, atol=1e-9)
    assert takeoffs[0] == pytest.approx(v_to, abs=1e-9)
    # the lean: the touch-down moves by d_e e relative to the foot against the cycle at e = 0
    _, d_e = periodic_perturbation_response(params)
    e_push = e
    e = 0.0
    J0 = np.column_stack([cycle(d)[0] - cycle(np.zeros(2))[0] for d in np.eye(2)])
    td0 = np.linalg.solve(np.eye(2) - J0, cycle(np.zeros(2))[0])
    assert td[0] - td0[0] == pytest.approx(d_e * e_push, abs=1e-9)
