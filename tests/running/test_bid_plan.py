"""Tests of the BID planner: boundary conditions, focusing, targeting, stance feedback."""

import numpy as np
import pytest

from loco_drake.errors import ConfigError, InfeasibleError
from loco_drake.running import BidInputs, plan_bid, plan_bid_inputs
from loco_drake.running.flight import ballistic_state

TOL = 1e-9
TERMINALS = ["stop", "velocity"]


def _apex_floor(case, i):
    floors = case["floor_heights"]
    return floors[min(i + 1, len(floors) - 1)]


@pytest.mark.parametrize("phase", ["flight", "stance"])
@pytest.mark.parametrize("terminal", TERMINALS)
def test_boundary_conditions_hold(bid, terminal, phase):
    """Every vertical (6.9, 6.15) and horizontal (6.18) condition of every previewed stance
    holds to 1e-9, and consecutive stances are joined by ballistic flights (6.3)–(6.4)."""
    rng = np.random.default_rng(1)
    g = bid.G
    for _ in range(15):
        case = bid.make_case(rng, n=int(rng.integers(2, 5)), phase=phase)
        if phase == "stance":
            case["time_in_phase"] = 0.0
        plan = plan_bid(**case, terminal=terminal)
        n = len(case["floor_heights"])
        if phase == "flight":
            pos, vel = ballistic_state(
                case["com_position"], case["com_velocity"], plan.time_to_touchdown
            )
            np.testing.assert_allclose(plan.touchdown_states[0], [pos, vel], atol=TOL)
        for i in range(n):
            c, T = plan.coefficients[i], plan.stance_times[i]
            td, to = plan.touchdown_states[i], plan.takeoff_states[i]
            np.testing.assert_allclose(bid.poly(c, 0.0), td[0], atol=TOL)
            np.testing.assert_allclose(bid.poly(c, 0.0, 1), td[1], atol=TOL)
            for t in (0.0, T):  # zero leg force at touch-down and take-off
                np.testing.assert_allclose(bid.poly(c, t, 2), [0.0, 0.0, -g], atol=TOL)
            np.testing.assert_allclose(bid.poly(c, T), to[0], atol=TOL)
            np.testing.assert_allclose(bid.poly(c, T, 1), to[1], atol=TOL)
            assert c[2, 5] == 0.0  # z is 4th order
            assert td[0, 2] == pytest.approx(
                case["floor_heights"][i] + plan.touchdown_heights[i], abs=TOL
            )
            if i == n - 1 and terminal == "stop":
                assert to[1, 2] == pytest.approx(0.0, abs=TOL)
            else:
                apex = to[0, 2] + to[1, 2] ** 2 / (2 * g)
                assert apex == pytest.approx(
                    _apex_floor(case, i) + case["apex_heights"][i], abs=TOL
                )
                assert to[1, 2] > 0.0
            if i + 1 < n:
                pos, vel = ballistic_state(to[0], to[1], plan.flight_times[i])
                np.testing.assert_allclose(plan.touchdown_states[i + 1], [pos, vel], atol=TOL)
                # fifth horizontal condition (6.18)/(6.19)
                np.testing.assert_allclose(
                    to[0, :2] + plan.flight_times[i] * to[1, :2],
                    plan.touchdown_states[i + 1, 0, :2],
                    atol=TOL,
                )
                np.testing.assert_allclose(
                    plan.touchdown_times[i + 1] - plan.touchdown_times[i],
                    T + plan.flight_times[i],
                    atol=TOL,
                )


def test_focus_is_true_minimiser(bid):
    """Along the one-parameter family left by (6.18) the planned profile minimises the
    mean-square deviation of the force-line intersection: a dense scan of the free parameter
    (deviation by quadrature of (6.21)) finds nothing lower."""
    rng = np.random.default_rng(2)
    for _ in range(8):
        case = bid.make_case(rng)
        plan = plan_bid(**case, terminal="velocity")
        for i in range(len(case["floor_heights"])):
            c, T, Tf = plan.coefficients[i], plan.stance_times[i], plan.flight_times[i]
            r = bid.null_direction(T, Tf)
            span = 2.0 * np.abs(c[:2, 3:]).max()
            betas = span * np.linspace(-1.0, 1.0, 4001)
            floor = case["floor_heights"][i]
            for axis in range(2):
                family = c[axis] + betas[:, None] * r
                _, ms = bid.mean_intersection(family, c[2], floor, T)
                _, ms0 = bid.mean_intersection(c[axis], c[2], floor, T)
                assert ms.min() >= ms0[0] * (1.0 - 1e-9) - 1e-15
                # the optimum is strict: moving by 1 % of the span costs something
                assert ms[2000 + 20] > ms0[0] and ms[2000 - 20] > ms0[0]


@pytest.mark.parametrize("phase", ["flight", "stance"])
@pytest.mark.parametrize("terminal", TERMINALS)
def test_targets_reached_and_deadbeat(bid, terminal, phase):
    """Every previewed foothold (mean force-line intersection by quadrature, (6.27)) but the
    free one equals its target to 1e-9, and the final take-off velocity meets the terminal
    constraint ((6.41): full stop, or the commanded velocity)."""
    rng = np.random.default_rng(3)
    for trial in range(12):
        case = bid.make_case(rng, n=int(rng.integers(2, 5)), phase=phase)
        if phase == "stance":
            case["time_in_phase"] = 0.0
        v_cmd = rng.normal(0.0, 1.0, 2) if trial % 2 else None
        plan = plan_bid(**case, terminal=terminal, terminal_velocity=v_cmd)
        n = len(case["floor_heights"])
        for i in range(n):
            c = plan.coefficients[i]
            mean, _ = bid.mean_intersection(
                c[:2], c[2], case["floor_heights"][i], plan.stance_times[i]
            )
            np.testing.assert_allclose(mean, plan.footholds[i, :2], atol=TOL)
            if i != plan.free_index:
                np.testing.assert_allclose(mean, case["desired_footholds"][i], atol=TOL)
        final = plan.takeoff_states[-1, 1]
        if terminal == "stop":
            np.testing.assert_allclose(final, 0.0, atol=TOL)
        else:
            if v_cmd is None:
                lag = 2 if n >= 3 else 1
                mid = plan.touchdown_times + 0.5 * plan.stance_times
                feet = case["desired_footholds"]
                v_cmd = (feet[-1] - feet[-1 - lag]) / (mid[-1] - mid[-1 - lag])
            np.testing.assert_allclose(final[:2], v_cmd, atol=TOL)
        np.testing.assert_allclose(plan.terminal_velocity, final[:2], atol=TOL)


def test_stance_feedback_is_continuous_along_the_plan(bid):
    """Re-planning at touch-down and throughout stance with the CoM on the planned profile
    (6.43) keeps the flight plan: same frozen profile, same predicted take-off, and the
    second aim point stays on its target."""
    rng = np.random.default_rng(4)
    for terminal in TERMINALS:
        case = bid.make_case(rng, n=3)
        plan0 = plan_bid(**case, terminal=terminal)
        feet = case["desired_footholds"].copy()
        feet[0] = plan0.footholds[0, :2]
        stance = dict(case, phase="stance", desired_footholds=feet)
        if terminal == "velocity":  # keep the commanded velocity of the flight plan
            stance["terminal_velocity"] = plan0.terminal_velocity
        td = plan0.touchdown_states[0]
        at_td = plan_bid(
            **dict(stance, com_position=td[0], com_velocity=td[1], time_in_phase=0.0),
            terminal=terminal,
        )
        np.testing.assert_allclose(at_td.coefficients, plan0.coefficients, atol=TOL)
        frozen = at_td.coefficients[0]
        for ts in np.linspace(0.0, plan0.stance_times[0], 7):
            plan = plan_bid(
                **dict(
                    stance,
                    com_position=plan0.position(ts),
                    com_velocity=plan0.velocity(ts),
                    time_in_phase=ts,
                ),
                terminal=terminal,
                current_stance_coefficients=frozen,
            )
            np.testing.assert_allclose(plan.takeoff_states[0], plan0.takeoff_states[0], atol=TOL)
            np.testing.assert_allclose(plan.aim_points, plan0.aim_points, atol=TOL)
            np.testing.assert_allclose(plan.aim_points[1, :2], feet[1], atol=TOL)
            assert plan.time_to_touchdown == pytest.approx(
                plan0.touchdown_times[1] - plan0.touchdown_times[0] - ts, abs=TOL
            )


@pytest.mark.parametrize("propagate", [False, True])
def test_stance_feedback_after_perturbation(bid, propagate):
    """After a velocity kick in stance, (6.43) adds the frozen profile's remaining increment to
    the measured state (the printed form keeps the planned position increment; the propagated
    form also carries the velocity error over the remaining time, matching a point mass under
    the frozen force); the new free foothold restores the terminal constraint."""
    rng = np.random.default_rng(5)
    case = bid.make_case(rng, n=3, phase="stance")
    case["time_in_phase"] = 0.0
    plan0 = plan_bid(**case)
    ts = 0.4 * plan0.stance_times[0]
    kick = np.array([0.3, -0.2, 0.1])
    plan = plan_bid(
        **dict(
            case,
            com_position=plan0.position(ts),
            time_in_phase=ts,
            com_velocity=plan0.velocity(ts) + kick,
        ),
        current_stance_coefficients=plan0.coefficients[0],
        propagate_velocity_error=propagate,
    )
    rest = plan0.stance_times[0] - ts
    shift = kick * rest if propagate else 0.0 * kick
    np.testing.assert_allclose(
        plan.takeoff_states[0], plan0.takeoff_states[0] + [shift, kick], atol=TOL
    )
    if propagate:  # equals integrating the perturbed point mass with the frozen force
        state = np.concatenate([plan0.position(ts), plan0.velocity(ts) + kick])
        h, steps = rest / 200, 200
        for j in range(steps):  # the acceleration is a cubic: Simpson/RK4 is exact
            t = ts + j * h
            a0, a1, a2 = (plan0.acceleration(t + d) for d in (0.0, h / 2, h))
            state = state + np.concatenate(
                [h * state[3:] + h * h / 6 * (a0 + 2 * a1), h / 6 * (a0 + 4 * a1 + a2)]
            )
        np.testing.assert_allclose(state, plan.takeoff_states[0].ravel(), atol=1e-9)
    np.testing.assert_allclose(plan.takeoff_states[-1, 1], 0.0, atol=TOL)
    assert np.linalg.norm(plan.aim_points[1, :2] - plan0.aim_points[1, :2]) > 1e-3


def _rk4(bid, plan, mass, state, T, steps=400):
    """Point mass under gravity with the planned external force of the current stance."""
    return bid.rk4_point_mass(state, T, lambda t: plan.desired_external_force(t, mass) / mass
                          + np.array([0.0, 0.0, -9.81]), steps)


def test_integrated_force_reproduces_takeoff(bid):
    """Integrating a point mass under gravity with the planned leg force (6.45) from the
    touch-down state reproduces the planned take-off state; the leg only pushes (F_z ≥ 0)."""
    rng = np.random.default_rng(6)
    mass = 50.0
    for _ in range(4):
        case = bid.make_case(rng)
        plan = plan_bid(**case, terminal="velocity")
        T = plan.stance_times[0]
        end = _rk4(bid, plan, mass, plan.touchdown_states[0].ravel(), T)
        np.testing.assert_allclose(end, plan.takeoff_states[0].ravel(), atol=1e-9)
        fz = plan.desired_external_force(np.linspace(0.0, T, 50), mass)[2]
        assert np.all(fz >= -1e-9)
        np.testing.assert_allclose(
            plan.desired_force(0.3 * T, mass) - plan.desired_external_force(0.3 * T, mass),
            [0.0, 0.0, -mass * 9.81],
            atol=1e-9,
        )


def test_touchdown_safeguard_prevents_non_real_touchdown(bid):
    """A flight whose ballistic apex lies below the desired touch-down height has no real
    touch-down time (6.6); the safeguard (6.8) lowers the height to apex - margin, reports
    it, and the plan is finite."""
    rng = np.random.default_rng(7)
    case = bid.make_case(rng)
    clean = plan_bid(**case)
    assert clean.safeguard_count == 0
    floor, td = case["floor_heights"][0], case["touchdown_heights"][0]
    z, zd = floor + td - 0.1, 0.3
    case["com_position"] = np.array([0.0, 0.0, z])
    case["com_velocity"] = np.array([1.0, 0.0, zd])
    radicand = 2 * (z - floor - td) / bid.G + (zd / bid.G) ** 2
    assert radicand < 0.0  # the unguarded (6.6) would be complex
    plan = plan_bid(**case, min_apex_above_touchdown=0.02)
    assert plan.safeguard_active[0] and plan.safeguard_count >= 1
    energy = z + zd**2 / (2 * bid.G)
    assert plan.touchdown_heights[0] == pytest.approx(energy - floor - 0.02, abs=TOL)
    assert np.all(np.isfinite(plan.coefficients)) and plan.time_to_touchdown > 0.0
    # a designed apex within the margin of the next touch-down is guarded in the preview
    case["apex_heights"] = np.array(case["apex_heights"])
    case["apex_heights"][0] = case["touchdown_heights"][1] + 0.01
    plan = plan_bid(**case, min_apex_above_touchdown=0.02)
    assert plan.safeguard_active[1]
    assert plan.touchdown_heights[1] == pytest.approx(case["apex_heights"][0] - 0.02, abs=TOL)


@pytest.mark.parametrize(
    "change, error, text",
    [
        ({"stance_times": [0.25, 0.0, 0.25]}, ConfigError, "stance_times[1]"),
        ({"stance_times": -0.2}, ConfigError, "stance_times[0]"),
        ({"apex_heights": [0.8, 1.0, 1.0]}, ConfigError, "apex_heights[0]"),
        ({"com_velocity": [np.nan, 0.0, 0.0]}, ConfigError, "com_velocity"),
        (
            {"desired_footholds": [[0.0, np.nan], [1.0, 0.0], [2.0, 0.0]]},
            ConfigError,
            "desired_footholds",
        ),
        ({"phase": "hop"}, ConfigError, "phase"),
        ({"terminal": "halt"}, ConfigError, "terminal"),
        ({"floor_heights": [0.0]}, ConfigError, "N >= 2"),
        ({"touchdown_heights": [0.9, 0.9]}, ConfigError, "touchdown_heights"),
        ({"phase": "stance", "time_in_phase": 0.1}, ConfigError, "current_stance_coefficients"),
        ({"phase": "stance", "time_in_phase": 0.5}, ConfigError, "time_in_phase"),
        ({"floor_heights": [0.0, -0.6, -0.6]}, InfeasibleError, "apex"),
        (
            {"desired_footholds": [[0.5, 0.0], [3.0, 0.0], [3.5, 0.0]], "max_leg_length": 1.2},
            InfeasibleError,
            "desired_footholds[1]",
        ),
    ],
)
def test_invalid_inputs_are_named(change, error, text):
    """Bad or infeasible inputs raise ConfigError/InfeasibleError naming what is wrong."""
    case = {
        "com_position": [0.0, 0.0, 1.0],
        "com_velocity": [1.0, 0.0, 0.2],
        "phase": "flight",
        "time_in_phase": 0.05,
        "floor_heights": [0.0, 0.0, 0.0],
        "stance_times": 0.25,
        "apex_heights": 1.0,
        "touchdown_heights": 0.9,
        "desired_footholds": [[0.5, 0.1], [1.0, -0.1], [1.5, 0.1]],
    }
    case.update(change)
    with pytest.raises(error) as info:
        plan_bid(**case)
    assert text in str(info.value)


def test_inputs_are_validated_and_normalised_once():
    """:class:`BidInputs` checks on construction (naming field and value), stores the
    per-stance scalars as (N,) arrays and the perturbation as a 3-tuple, re-validates on
    ``dataclasses.replace``; planning from it equals the keyword form bit for bit."""
    import dataclasses

    case = {
        "com_position": [0.0, 0.0, 1.0],
        "com_velocity": [1.0, 0.0, 0.2],
        "phase": "flight",
        "time_in_phase": 0.05,
        "floor_heights": [0.0, 0.02, 0.0],
        "stance_times": 0.25,
        "apex_heights": 1.0,
        "touchdown_heights": 0.9,
        "desired_footholds": [[0.5, 0.1], [1.0, -0.1], [1.5, 0.1]],
    }
    inputs = BidInputs(**case, terminal="velocity", perturbation_acceleration=[0.5, 0.0, 0.0],
                       stance_perturbation_share=0.5)
    np.testing.assert_array_equal(inputs.stance_times, [0.25, 0.25, 0.25])
    assert inputs.perturbation_acceleration == (0.5, 0.0, 0.0)
    assert inputs.stance_perturbation == (0.25, 0.0, 0.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        inputs.phase = "stance"
    a = plan_bid_inputs(inputs)
    b = plan_bid(**case, terminal="velocity", perturbation_acceleration=[0.5, 0.0, 0.0],
                 stance_perturbation_share=0.5)
    for name in ("coefficients", "touchdown_times", "touchdown_states", "footholds"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    with pytest.raises(ConfigError, match=r"stance_perturbation_share=2"):
        BidInputs(**case, stance_perturbation_share=2)
    with pytest.raises(ConfigError, match=r"touchdown_heights\[1\]=-0.1"):
        dataclasses.replace(inputs, touchdown_heights=[0.9, -0.1, 0.9])
    with pytest.raises(TypeError):  # the options are keyword-only
        BidInputs(*case.values(), "stop", None)
