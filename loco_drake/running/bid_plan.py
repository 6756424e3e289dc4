"""BID replanning with foot targeting (thesis §6.4.3, §6.5, (6.37)–(6.45)).

:func:`plan_bid_inputs` is called every control tick with the measured CoM state, one
:class:`~loco_drake.running.bid_inputs.BidInputs` (:func:`plan_bid` takes its fields by
keyword). It previews N ≥ 2 stance phases (with the flights between them) and returns a
:class:`BidPlan` whose first stance profile gives the desired CoM force (6.44) and whose
footholds give the next two foot aim points.

Foot targeting (6.40)–(6.42): every previewed foothold except the free one equals its target;
the free one is the control variable, fixed by a terminal constraint on the horizontal take-off
velocity after the last previewed stance (affine in the free foothold through the maps of
:func:`~loco_drake.running.preview.horizontal_maps`). Terminal options:

* ``"stop"``: ``ẋ_TO,N = 0`` (the thesis' full stop; the last stance ends with ``ż_TO = 0``);
* ``"velocity"``: ``ẋ_TO,N = v_terminal``, the commanded velocity, or by default the mean
  velocity implied by the spacing and timing of the last targets (under a known
  perturbation: as the mean velocity of the flight after the last stance).

In flight the first foothold is free; in stance the current profile is frozen (feed-forward)
and the second foothold is free, with the take-off predicted by the stance feedback (6.43).

A known perturbation force ``F_p`` on the CoM (e.g. a disturbance observer's estimate),
passed as ``perturbation_acceleration = F_p/m``, is assumed constant over the preview: the
flights are ballistic in ``g_vec + F_p/m``, the stance profiles meet "no leg force" at both
ends, focus the *leg* force and target the feet in these perturbed dynamics (the extension
of (6.3)–(6.42) in :mod:`loco_drake.running.preview`). The leg then supplies
``m (ẍ_plan - g_vec) - F_p`` (:meth:`BidPlan.desired_external_force`).

A point foot has to lean the whole CoM motion into a push. A flat foot can carry part of it
with its centre of pressure: with ``stance_perturbation_share`` s < 1 the stance profiles
are planned for ``s F_p`` (boundary conditions and focusing) while the flights keep the full
``F_p``. The leg force is still ``m (ẍ_plan - g_vec) - F_p``; its line then passes the
focused point with the offset of the force ``(1 - s) F_p`` (it jumps by ``-(1 - s) F_p`` at
touch-down and take-off), which the sole's centre of pressure and the angular-momentum task
absorb. ``s = 0`` focuses the total CoM force of the thesis' profiles and only predicts the
flights.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from loco_drake.errors import InfeasibleError
from loco_drake.running.bid_inputs import BidInputs
from loco_drake.running.flight import GRAVITY, touchdown_floats
from loco_drake.running.preview import StancePreview, frozen_foothold, preview_stances
from loco_drake.running.stance_profiles import evaluate, stance_feedback_takeoff

_G_VEC = np.array([0.0, 0.0, -GRAVITY])
_C3 = 10.0 / 3.0


@dataclass(frozen=True)
class BidPlan:
    """Result of one BID replanning; stance index 0 is the current or upcoming stance.

    Attributes:
        phase: ``"flight"`` or ``"stance"`` at planning time.
        terminal: terminal constraint used, ``"stop"`` or ``"velocity"``.
        free_index: index of the foothold used as control variable (0 in flight, 1 in stance).
        coefficients: stance polynomials, shape (N, 3, 6); ``[i, k]`` is axis k (x, y, z) of
            stance i, ascending powers of the time since its touch-down [s].
        stance_times: T_s per stance [s], (N,).
        flight_times: flight after each stance [s], (N,) (0 after a terminal full stop).
        touchdown_times: time from now to each touch-down [s], (N,) (≤ 0 for the current stance).
        touchdown_states: CoM [position; velocity] at each touch-down [m, m/s], (N, 2, 3).
        takeoff_states: CoM [position; velocity] at each take-off [m, m/s], (N, 2, 3).
        footholds: previewed foot positions (mean force-line intersections), (N, 3) [m].
        touchdown_heights: relative touch-down heights used [m], (N,).
        safeguard_active: where the touch-down safeguard (6.8) lowered them, (N,) bool.
        terminal_velocity: horizontal take-off velocity imposed after the last stance [m/s], (2,).
        leg_length_iterations: iterations of the leg-length adjustment (6.53) that produced it.
        perturbation_acceleration: the known perturbation ``F_p/m`` the plan was made for
            [m/s²], (3,).
        stance_perturbation_share: the share of it the stance profiles were planned for.
    """

    phase: str
    terminal: str
    free_index: int
    coefficients: np.ndarray
    stance_times: np.ndarray
    flight_times: np.ndarray
    touchdown_times: np.ndarray
    touchdown_states: np.ndarray
    takeoff_states: np.ndarray
    footholds: np.ndarray
    touchdown_heights: np.ndarray
    safeguard_active: np.ndarray
    terminal_velocity: np.ndarray
    leg_length_iterations: int = field(default=0)
    perturbation_acceleration: np.ndarray = field(default_factory=lambda: np.zeros(3))
    stance_perturbation_share: float = 1.0

    @property
    def aim_points(self) -> np.ndarray:
        """The next two foot aim points (current/upcoming stance foot, then the next), (2, 3)."""
        return self.footholds[:2].copy()

    @property
    def safeguard_count(self) -> int:
        """How many previewed touch-downs the safeguard (6.8) lowered."""
        return int(np.count_nonzero(self.safeguard_active))

    @property
    def time_to_touchdown(self) -> float:
        """Time until the next touch-down [s]."""
        return float(self.touchdown_times[self.free_index])

    def position(self, t_stance: float | np.ndarray, stance: int = 0) -> np.ndarray:
        """CoM position [m] at ``t_stance`` [s] after touch-down of ``stance``, (3,) or (3, M)."""
        return evaluate(self.coefficients[stance], t_stance, 0)

    def velocity(self, t_stance: float | np.ndarray, stance: int = 0) -> np.ndarray:
        """CoM velocity [m/s] in ``stance``, (3,) or (3, M)."""
        return evaluate(self.coefficients[stance], t_stance, 1)

    def acceleration(self, t_stance: float | np.ndarray, stance: int = 0) -> np.ndarray:
        """CoM acceleration [m/s²] in ``stance``, (3,) or (3, M)."""
        return evaluate(self.coefficients[stance], t_stance, 2)

    def desired_force(self, t_stance: float | np.ndarray, mass: float) -> np.ndarray:
        """Desired total CoM force ``m [ẍ, ÿ, z̈]`` [N] in the current stance, (6.44)."""
        return mass * self.acceleration(t_stance, 0)

    def desired_external_force(self, t_stance: float | np.ndarray, mass: float) -> np.ndarray:
        """Desired external (leg) force ``F_CoM,des - m g_vec - F_p`` [N] in the current
        stance, (6.45) (``F_p`` the perturbation the plan was made for)."""
        acc = self.acceleration(t_stance, 0)
        g = _G_VEC + self.perturbation_acceleration
        return mass * (acc - (g if acc.ndim == 1 else g[:, None]))


def plan_bid_inputs(inputs: BidInputs) -> BidPlan:
    """Plan the BID running preview from the measured CoM state, (6.3)–(6.45).

    Args:
        inputs: the validated inputs of this tick, a
            :class:`~loco_drake.running.bid_inputs.BidInputs`.

    Raises:
        InfeasibleError: if a target cannot be reached by the preview.
    """
    n = inputs.floor_heights.shape[0]
    t_s = inputs.stance_times.tolist()
    head = _flight_head(inputs) if inputs.phase == "flight" else _stance_head(inputs)
    k = head.free_index
    stances = _preview(inputs, k, head.touchdown[0][2], head.touchdown[1][2])
    flights = head.flights + [st.flight_time for st in stances]
    dz_used = head.touchdown_heights + [st.touchdown_height for st in stances[1:]]
    guard = head.safeguard + [st.safeguard_active for st in stances[1:]]
    td_times = [head.first_touchdown_time]  # stance 0
    for i in range(1, n):
        td_times.append(td_times[-1] + t_s[i - 1] + flights[i - 1])
    feet = inputs.desired_footholds.tolist()
    v_term = _terminal_velocity(inputs, td_times, feet, flights[-1])
    state0 = head.touchdown[0][:2], head.touchdown[1][:2]
    e, e_s = inputs.perturbation_acceleration, inputs.stance_perturbation
    feet[k] = _solve_free_foothold(stances, state0, feet, k, v_term, e, e_s)
    coefficients, td_states, to_states = _forward_pass(stances, state0, feet, k, t_s, e, e_s)
    footholds = np.empty((n, 3))
    footholds[:, :2] = head.footholds + feet[k:]
    footholds[:, 2] = inputs.floor_heights
    plan = BidPlan(
        inputs.phase,
        inputs.terminal,
        k,
        np.array(head.coefficients + coefficients),
        inputs.stance_times,
        np.array(flights),
        np.array(td_times),
        np.array(head.touchdown_states + td_states),
        np.array(head.takeoff_states + to_states),
        footholds,
        np.array(dz_used),
        np.array(guard),
        np.array(v_term),
        perturbation_acceleration=np.array(e),
        stance_perturbation_share=inputs.stance_perturbation_share,
    )
    if inputs.max_leg_length is not None:
        _check_reach(plan, inputs.max_leg_length)
    return plan


def plan_bid(*args, **kwargs) -> BidPlan:
    """:func:`plan_bid_inputs` of ``BidInputs(*args, **kwargs)``: the fields of
    :class:`~loco_drake.running.bid_inputs.BidInputs` (positionally up to ``terminal``, the
    rest by keyword) are validated, then planned from.

    Raises:
        ConfigError: for malformed inputs (shape, NaN, T_s ≤ 0, apex not above touch-down).
        InfeasibleError: if a target cannot be reached by the preview.
    """
    return plan_bid_inputs(BidInputs(*args, **kwargs))


plan_bid.__signature__ = inspect.signature(BidInputs).replace(return_annotation=BidPlan)


class _Head(NamedTuple):
    """What precedes the previewed chain: the first touch-down to plan from and, in stance,
    the frozen current stance (lists, one entry per stance before the free one)."""

    free_index: int
    touchdown: tuple  # ([x, y, z], [vx, vy, vz]) of the first previewed touch-down
    first_touchdown_time: float  # time from now to the touch-down of stance 0
    flights: list
    touchdown_heights: list
    safeguard: list
    coefficients: list
    touchdown_states: list
    takeoff_states: list
    footholds: list


def _flight_head(inp: BidInputs) -> _Head:
    """Flight: the upcoming touch-down (6.6)–(6.8) is the first previewed one."""
    pos, vel, dt, dz_td, active = touchdown_floats(
        inp.com_position.tolist(),
        inp.com_velocity.tolist(),
        float(inp.floor_heights[0]),
        float(inp.touchdown_heights[0]),
        inp.min_apex_above_touchdown,
        inp.perturbation_acceleration,
    )
    return _Head(0, (pos, vel), dt, [], [dz_td], [active], [], [], [], [])


def _stance_head(inp: BidInputs) -> _Head:
    """Stance: frozen profile, take-off by stance feedback (6.43), then the flight to TD 2."""
    frozen = inp.current_stance_coefficients
    if frozen is None:
        frozen = _touchdown_stance(inp)
    t0, ts = float(inp.stance_times[0]), inp.time_in_phase
    floor0 = float(inp.floor_heights[0])
    to_pos, to_vel = stance_feedback_takeoff(
        inp.com_position, inp.com_velocity, frozen, t0, ts, inp.propagate_velocity_error
    )
    pos, vel, dt, dz_td, active = touchdown_floats(
        to_pos.tolist(),
        to_vel.tolist(),
        float(inp.floor_heights[1]),
        float(inp.touchdown_heights[1]),
        inp.min_apex_above_touchdown,
        inp.perturbation_acceleration,
    )
    foot = frozen_foothold(frozen, t0, floor0)
    return _Head(
        1,
        (pos, vel),
        -ts,
        [dt],
        [float(frozen[2, 0]) - floor0, dz_td],
        [False, active],
        [frozen.tolist()],
        [frozen[:, :2].T.tolist()],
        [[to_pos.tolist(), to_vel.tolist()]],
        [foot],
    )


def _forward_pass(stances, state0, feet, k, t_s, e, e_s) -> tuple[list, list, list]:
    """Stance polynomials and states with the solved footholds, (6.38)–(6.39), as lists;
    ``e`` the perturbation acceleration of the flights, ``e_s`` the one the stance profiles
    are planned for [m/s²] (module docstring)."""
    (x0, y0), (vx, vy) = state0
    fx_e, fy_e = e[0], e[1]
    ex, ey, ez = e_s
    coefficients, td_states, to_states = [], [], []
    for j, st in enumerate(stances):
        (fx, fy), T = feet[k + j], t_s[k + j]
        (cp4, cp5), (cv4, cv5), (cf4, cf5), (ce4, ce5) = (
            st.maps.coef_position,
            st.maps.coef_velocity,
            st.maps.coef_foot,
            st.maps.coef_accel,
        )
        s00, s01, s10, s11 = st.maps.state_map
        m0, m1 = st.maps.foot_map
        n0, n1 = st.maps.accel_map
        x4 = cp4 * x0 + cv4 * vx + cf4 * fx + ce4 * ex
        x5 = cp5 * x0 + cv5 * vx + cf5 * fx + ce5 * ex
        y4 = cp4 * y0 + cv4 * vy + cf4 * fy + ce4 * ey
        y5 = cp5 * y0 + cv5 * vy + cf5 * fy + ce5 * ey
        tt = _C3 * T * T
        a = st.a
        coefficients.append(
            [
                [x0, vx, 0.5 * ex, -2.0 * T * x4 - tt * x5, x4, x5],
                [y0, vy, 0.5 * ey, -2.0 * T * y4 - tt * y5, y4, y5],
                [st.z_td, st.zd_td, -0.5 * (GRAVITY - ez), -2.0 * a * T, a, 0.0],
            ]
        )
        td_states.append([[x0, y0, st.z_td], [vx, vy, st.zd_td]])
        x_to = s00 * x0 + s01 * vx + m0 * fx + n0 * ex
        vx = s10 * x0 + s11 * vx + m1 * fx + n1 * ex
        y_to = s00 * y0 + s01 * vy + m0 * fy + n0 * ey
        vy = s10 * y0 + s11 * vy + m1 * fy + n1 * ey
        to_states.append([[x_to, y_to, st.z_to], [vx, vy, st.zd_to]])
        tf = st.flight_time
        h = 0.5 * tf * tf
        x0, y0 = x_to + tf * vx + h * fx_e, y_to + tf * vy + h * fy_e
        vx, vy = vx + tf * fx_e, vy + tf * fy_e
    return coefficients, td_states, to_states


def _preview(inp: BidInputs, k: int, z_td: float, zd_td: float) -> list[StancePreview]:
    return preview_stances(
        k,
        z_td,
        zd_td,
        inp.floor_heights.tolist(),
        inp.stance_times.tolist(),
        inp.apex_heights.tolist(),
        inp.touchdown_heights.tolist(),
        inp.terminal == "stop",
        inp.min_apex_above_touchdown,
        GRAVITY - inp.perturbation_acceleration[2],
        GRAVITY - inp.stance_perturbation[2],
    )


def _touchdown_stance(inp: BidInputs) -> np.ndarray:
    """Profile of a stance starting now from the measured state on ``desired_footholds[0]``."""
    st = _preview(inp, 0, float(inp.com_position[2]), float(inp.com_velocity[2]))[0]
    T = float(inp.stance_times[0])
    out = np.zeros((3, 6))
    m = st.maps
    e = inp.stance_perturbation
    for axis in range(2):
        p, v, f = inp.com_position[axis], inp.com_velocity[axis], inp.desired_footholds[0, axis]
        p4 = m.coef_position[0] * p + m.coef_velocity[0] * v + m.coef_foot[0] * f
        p5 = m.coef_position[1] * p + m.coef_velocity[1] * v + m.coef_foot[1] * f
        p4 += m.coef_accel[0] * e[axis]
        p5 += m.coef_accel[1] * e[axis]
        out[axis] = p, v, 0.5 * e[axis], -2.0 * T * p4 - _C3 * T * T * p5, p4, p5
    out[2, :5] = st.z_td, st.zd_td, -0.5 * (GRAVITY - e[2]), -2.0 * st.a * T, st.a
    return out


def _solve_free_foothold(stances, state0, feet, k, v_term, e, e_s) -> tuple[float, float]:
    """Free foothold from the terminal take-off velocity, (6.40)-(6.42).

    Touch-down states are propagated as ``affine + slope * f`` in the free foothold ``f``
    (the slope is the same for x and y; the perturbation accelerations ``e`` of the flights
    and ``e_s`` of the stances only enter the affine part); the final take-off velocity must
    equal ``v_term``.
    """
    result = []
    for axis in range(2):
        p, v = state0[0][axis], state0[1][axis]
        ea, fa = e_s[axis], e[axis]
        dp = dv = 0.0
        for j, st in enumerate(stances):
            s, fm, am = st.maps.state_map, st.maps.foot_map, st.maps.accel_map
            if j == 0:
                p, v, dp, dv = (
                    s[0] * p + s[1] * v + am[0] * ea,
                    s[2] * p + s[3] * v + am[1] * ea,
                    fm[0],
                    fm[1],
                )
            else:
                f = feet[k + j][axis]
                p, v, dp, dv = (
                    s[0] * p + s[1] * v + fm[0] * f + am[0] * ea,
                    s[2] * p + s[3] * v + fm[1] * f + am[1] * ea,
                    s[0] * dp + s[1] * dv,
                    s[2] * dp + s[3] * dv,
                )
            if j + 1 < len(stances):
                tf = st.flight_time
                p, dp = p + tf * v + 0.5 * tf * tf * fa, dp + tf * dv
                v = v + tf * fa
        if abs(dv) < 1e-12:
            raise InfeasibleError(
                f"the terminal take-off velocity does not depend on foothold {k}; "
                "the preview cannot reach the targets"
            )
        result.append((v_term[axis] - v) / dv)
    return tuple(result)


def _terminal_velocity(inp: BidInputs, td_times: list, feet: list, flight: float):
    """Terminal take-off velocity (2,): zero, the given one, or the targets' mean velocity
    ``v̄`` as the mean velocity of the flight after the last stance, ``v̄ - e T_f/2`` under
    the perturbation acceleration ``e`` (``v̄`` without one)."""
    if inp.terminal == "stop":
        return (0.0, 0.0)
    if inp.terminal_velocity is not None:
        return tuple(inp.terminal_velocity.tolist())
    ex, ey, _ = inp.perturbation_acceleration
    n = inp.floor_heights.shape[0]
    lag = 2 if n >= 3 else 1  # two steps cancel the lateral left/right alternation
    t_s = inp.stance_times.tolist()
    dt = td_times[-1] + 0.5 * t_s[-1] - td_times[-1 - lag] - 0.5 * t_s[-1 - lag]
    (xa, ya), (xb, yb) = feet[-1 - lag], feet[-1]
    return ((xb - xa) / dt - 0.5 * ex * flight, (yb - ya) / dt - 0.5 * ey * flight)


def _check_reach(plan: BidPlan, max_leg_length: float) -> None:
    k = plan.free_index
    legs = np.linalg.norm(plan.touchdown_states[k:, 0] - plan.footholds[k:], axis=1)
    if np.any(legs > max_leg_length):
        i = k + int(np.argmax(legs))
        raise InfeasibleError(
            f"desired_footholds[{i}]={plan.footholds[i, :2].tolist()} is out of reach: "
            f"touch-down leg length {legs[i - k]:.3f} m > max_leg_length={max_leg_length!r}"
        )
