"""BID preview under a known constant perturbation force (extension of (6.3)–(6.42)).

The planned CoM trajectory must be a solution of ``m ẍ = F_leg + m g_vec + F_p`` with the
planned leg force in stance and no leg force in flight; every check here is independent of
the closed forms of :mod:`loco_drake.running.preview` (numerical integration, Gauss–Legendre
quadrature of the force-line intersection, a dense scan of the focusing parameter).
"""

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.running import plan_bid

MASS = 50.0
G_VEC = np.array([0.0, 0.0, -9.81])
# Gauss–Legendre nodes on [0, 1]: exact for polynomial integrands of degree ≤ 39.
_X, _W = np.polynomial.legendre.leggauss(20)
NODES01, WEIGHTS01 = 0.5 * (_X + 1.0), 0.5 * _W


def _perturbation(rng) -> np.ndarray:
    """A push of up to 3 m/s² horizontally (150 N on 50 kg) and ±1 m/s² vertically."""
    return np.concatenate([rng.uniform(-3.0, 3.0, 2), rng.uniform(-1.0, 1.0, 1)])


def _leg_force(plan, i, t):
    """Planned leg (contact) force of stance ``i`` at ``t`` since its touch-down [N]."""
    k = np.arange(6)
    row2 = np.where(k >= 2, k * (k - 1) * t ** np.maximum(k - 2, 0), 0.0)
    return MASS * (plan.coefficients[i] @ row2 - G_VEC - plan.perturbation_acceleration)


def _leg_intersection(horizontal, z_coefficients, e_h, e_z, T, floor):
    """Mean and mean-square deviation of where the leg-force line meets the floor, (6.21)
    with the leg force ``m (ẍ - e) - m g_vec``, by quadrature of the direct formula;
    ``horizontal`` (K, 6) profiles of one or more axes with perturbations ``e_h`` (K,)."""
    t = NODES01 * T
    k = np.arange(6)
    rows0 = t[:, None] ** k
    rows2 = np.where(k >= 2, k * (k - 1) * t[:, None] ** np.maximum(k - 2, 0), 0.0)
    h = np.atleast_2d(horizontal)
    force_z = rows2 @ z_coefficients + 9.81 - e_z
    force_h = h @ rows2.T - np.asarray(e_h, dtype=float).reshape(-1, 1)
    x_int = h @ rows0.T - force_h / force_z * (rows0 @ z_coefficients - floor)
    mean = x_int @ WEIGHTS01
    return mean, ((x_int - mean[:, None]) ** 2) @ WEIGHTS01


@pytest.mark.parametrize("share", [1.0, 0.5, 0.0])
@pytest.mark.parametrize("phase", ["flight", "stance"])
def test_planned_trajectory_solves_the_perturbed_dynamics(bid, phase, share):
    """Integrating ``m ẍ = F_leg + m g_vec + F_p`` through the whole preview (flights with no
    leg force, stances with the planned leg force) from the measured state passes through
    every planned touch-down and take-off state (1e-8); at both ends of each stance the leg
    force is ``-(1 - s) F_p`` (zero when the stance is planned for all of the perturbation,
    s = 1); each apex is met in the perturbed field ``g' = g - e_z``."""
    rng = np.random.default_rng(11)
    for _ in range(10):
        case = bid.make_case(rng, n=int(rng.integers(2, 5)), phase=phase)
        if phase == "stance":
            case["time_in_phase"] = 0.0
        e = _perturbation(rng)
        plan = plan_bid(
            **case,
            terminal="velocity",
            perturbation_acceleration=e,
            stance_perturbation_share=share,
        )
        np.testing.assert_allclose(plan.perturbation_acceleration, e)
        n = len(case["floor_heights"])
        state = np.concatenate([case["com_position"], case["com_velocity"]])
        if phase == "flight":
            state = bid.rk4_point_mass(state, plan.time_to_touchdown, lambda t, e=e: G_VEC + e)
        for i in range(n):
            np.testing.assert_allclose(state, plan.touchdown_states[i].ravel(), atol=1e-8)
            assert state[2] == pytest.approx(
                case["floor_heights"][i] + plan.touchdown_heights[i], abs=1e-9
            )
            T = plan.stance_times[i]
            for t in (0.0, T):
                np.testing.assert_allclose(
                    _leg_force(plan, i, t), -(1.0 - share) * MASS * e, atol=1e-8
                )
            state = bid.rk4_point_mass(
                state, T, lambda t, i=i, p=plan, e=e: _leg_force(p, i, t) / MASS + G_VEC + e
            )
            np.testing.assert_allclose(state, plan.takeoff_states[i].ravel(), atol=1e-8)
            if i + 1 < n:
                apex = state[2] + state[5] ** 2 / (2.0 * (9.81 - e[2]))
                floor = case["floor_heights"][i + 1]
                assert apex == pytest.approx(floor + case["apex_heights"][i], abs=1e-9)
                state = bid.rk4_point_mass(state, plan.flight_times[i], lambda t, e=e: G_VEC + e)


@pytest.mark.parametrize("share", [1.0, 0.5, 0.0])
def test_leg_force_is_focused_on_the_footholds_and_targets_are_met(bid, share):
    """The line of the leg force plus the share left to the sole, ``F_leg + (1 - s) F_p``
    (s = 1: the leg force alone, not the total CoM force), meets the floor on average at
    each planned foothold (quadrature); the targeted footholds are the desired ones and the
    last take-off velocity is the commanded one ((6.40)–(6.42) in the perturbed dynamics)."""
    rng = np.random.default_rng(12)
    for _ in range(10):
        case = bid.make_case(rng, n=int(rng.integers(2, 5)))
        e_full = _perturbation(rng)
        e = share * e_full
        v_cmd = rng.normal(0.0, 1.0, 2)
        plan = plan_bid(
            stance_perturbation_share=share,
            **case,
            terminal="velocity",
            terminal_velocity=v_cmd,
            perturbation_acceleration=e_full,
        )
        for i in range(len(case["floor_heights"])):
            c = plan.coefficients[i]
            mean, _ = _leg_intersection(
                c[:2], c[2], e[:2], e[2], plan.stance_times[i], case["floor_heights"][i]
            )
            np.testing.assert_allclose(mean, plan.footholds[i, :2], atol=1e-9)
        np.testing.assert_allclose(plan.footholds[1:, :2], case["desired_footholds"][1:], atol=1e-9)
        np.testing.assert_allclose(plan.takeoff_states[-1, 1, :2], v_cmd, atol=1e-9)


@pytest.mark.parametrize("share", [1.0, 0.5])
def test_perturbed_focus_is_the_true_minimiser(bid, share):
    """Along the profiles that keep the perturbed boundary conditions and the next
    touch-down, the planned one minimises the mean-square deviation of the floor
    intersection of the line of ``F_leg + (1 - s) F_p`` (a dense scan by quadrature finds
    nothing lower)."""
    rng = np.random.default_rng(13)
    for _ in range(6):
        case = bid.make_case(rng)
        e_full = _perturbation(rng)
        e = share * e_full
        plan = plan_bid(
            **case,
            terminal="velocity",
            perturbation_acceleration=e_full,
            stance_perturbation_share=share,
        )
        for i in range(len(case["floor_heights"])):
            c, T, Tf = plan.coefficients[i], plan.stance_times[i], plan.flight_times[i]
            r = bid.null_direction(T, Tf)
            betas = 2.0 * np.abs(c[:2, 3:]).max() * np.linspace(-1.0, 1.0, 2001)
            floor = case["floor_heights"][i]
            for axis in range(2):
                family = c[axis] + betas[:, None] * r
                _, ms = _leg_intersection(
                    family, c[2], np.full(len(betas), e[axis]), e[2], T, floor
                )
                _, ms0 = _leg_intersection(c[axis], c[2], [e[axis]], e[2], T, floor)
                assert ms.min() >= ms0[0] * (1.0 - 1e-9) - 1e-15
                assert ms[1000 + 10] > ms0[0] and ms[1000 - 10] > ms0[0]


def test_zero_perturbation_is_the_unperturbed_plan(bid):
    """``perturbation_acceleration = 0`` gives exactly the thesis' plan, and a push along -x
    moves the free foothold backwards (the foot is placed to brake less against it)."""
    rng = np.random.default_rng(14)
    case = bid.make_case(rng)
    plain = plan_bid(**case, terminal="velocity")
    zero = plan_bid(**case, terminal="velocity", perturbation_acceleration=np.zeros(3))
    np.testing.assert_array_equal(plain.coefficients, zero.coefficients)
    np.testing.assert_array_equal(plain.footholds, zero.footholds)
    direction = plain.footholds[-1, :2] - plain.footholds[0, :2]
    direction /= np.linalg.norm(direction)
    pushed = plan_bid(
        **case, terminal="velocity", perturbation_acceleration=np.append(-2.0 * direction, 0.0)
    )
    assert (pushed.footholds[0, :2] - plain.footholds[0, :2]) @ direction < -0.01


@pytest.mark.parametrize(
    "value, share, text",
    [
        ([0.0, 0.0, 9.81], 1.0, r"perturbation_acceleration=\[0.0, 0.0, 9.81\]"),
        ([np.nan, 0.0, 0.0], 1.0, "perturbation_acceleration"),
        ([1.0, 0.0], 1.0, "perturbation_acceleration"),
        ([1.0, 0.0, 0.0], 1.5, "stance_perturbation_share=1.5"),
    ],
)
def test_bad_perturbation_is_named(bid, value, share, text):
    """A perturbation that cancels gravity, is not finite or has the wrong shape, or a
    share outside [0, 1], is a ConfigError naming the field and value."""
    case = bid.make_case(np.random.default_rng(15))
    with pytest.raises(ConfigError, match=text):
        plan_bid(**case, perturbation_acceleration=value, stance_perturbation_share=share)


def test_default_terminal_is_the_mean_flight_velocity(bid):
    """Without a commanded terminal velocity, the last take-off under a known perturbation
    is the targets' mean velocity as the mean velocity of the flight after it,
    ``ẋ_TO,N + e T_f,N / 2`` (the unperturbed terminal for e = 0)."""
    rng = np.random.default_rng(16)
    for _ in range(5):
        case = bid.make_case(rng)
        e = np.append(rng.uniform(-3.0, 3.0, 2), 0.0)  # e_z = 0: same touch-down times
        plain = plan_bid(**case, terminal="velocity")
        pushed = plan_bid(**case, terminal="velocity", perturbation_acceleration=e)
        mean_flight = pushed.takeoff_states[-1, 1, :2] + 0.5 * e[:2] * pushed.flight_times[-1]
        np.testing.assert_allclose(mean_flight, plain.takeoff_states[-1, 1, :2], atol=1e-9)


def test_leash_expects_the_com_leaning_into_the_push():
    """With a zero leash the reference is re-anchored so that the measured CoM sits where
    the gait puts it; an expected lean moves that place, and so the new offset, by the lean."""
    from loco_drake.running import leash_reference_offset

    args = ([0.1, 0.0], [2.0, 0.1], [2.3, 0.0], [2.0, 0.0], 0.0, 0.2, (0.0, 0.0))
    plain = leash_reference_offset(*args)
    lean = np.array([0.07, -0.02])
    np.testing.assert_allclose(leash_reference_offset(*args, lean), plain - lean, atol=1e-12)
