"""Swing-foot and torso references for whole-body walking (4.14)–(4.17), (4.25).

Frame F is the sole frame (centre of the sole bottom, axes of the foot), so a foothold is the
position of F in contact.  All quantities are in the world frame W; spatial vectors follow
Drake: ``V_WF = [ω_WF; v_WF]`` [rad/s, m/s], ``A_WF = [ω̇_WF; a_WF]`` [rad/s², m/s²].

Position (4.14)–(4.15): x and y are 5th-order polynomials (position, velocity and
acceleration at both ends: zero rates at lift-off and touch-down); z is 6th order with the
seventh condition ``z(T_sw/2) = max(z_0, z_s, z_1) + clearance`` (above the highest of the
lift-off, stance and touch-down footholds: on stairs the swing passes over the stance
foot's tread).  On a step that changes height (stairs), x and y move only between
``t_lift = t_0 + f_lift T_sw`` and ``t_land = t_1 - f_land T_sw`` and rest before and after
it (still C²): the foot first rises, so its toe clears the riser ahead, and lands
vertically, so its heel clears the edge behind the target tread.  When step adjustment
moves the target, :meth:`SwingTrajectory.resolve` starts new polynomials at the current
time from the current reference position, velocity and acceleration, so the reference
stays C² (z keeps its mid-swing condition while it lies ahead, and is 5th order after it).

Orientation: the yaw of the lift-off foothold to the yaw of the target, as a
:class:`~loco_drake.tools.quaternions.QuaternionTrajectory` (3.25)–(3.30) with zero rates at
both ends; ω and ω̇ from (3.39), (3.42).  The target yaw is taken at lift-off.

Torso (note after 4.25): upright with the mean yaw of the two feet,
``ψ = ψ_L + wrap(ψ_R - ψ_L)/2``, its rates the mean of the feet's yaw rates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform

from loco_drake.errors import ConfigError
from loco_drake.tools.polynomials import solve_polynomial
from loco_drake.tools.quaternions import (
    QuaternionTrajectory,
    angular_acceleration,
    angular_velocity,
)
from loco_drake.tools.validation import as_finite_array, check_nonnegative, check_positive
from loco_drake.walking.footsteps import LEFT, RIGHT, FootstepPlan
from loco_drake.walking.gait import liftoff_time, swing_step, touchdown_time

_ZERO3 = np.zeros(3)


def yaw_quaternion(yaw: float) -> np.ndarray:
    """Unit quaternion ``[w, x, y, z]`` of a rotation by ``yaw`` [rad] about world z."""
    return np.array([math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw)])


def wrap_angle(angle: float) -> float:
    """``angle`` [rad] wrapped to ``[-π, π)``."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def mean_yaw(yaw_a: float, yaw_b: float) -> float:
    """Mean of two headings [rad] across the ±π cut: ``ψ_a + wrap(ψ_b - ψ_a)/2``."""
    return yaw_a + 0.5 * wrap_angle(yaw_b - yaw_a)


def quintic_to_rest(p0: float, v0: float, a0: float, p1: float, T: float) -> tuple:
    """Coefficients (ascending powers) of the quintic from ``(p0, v0, a0)`` at 0 to rest at
    ``p1`` at ``T`` [s]: (4.14) with zero final velocity and acceleration, in closed form.

    Solving the six boundary conditions of (3.3)–(3.4) by hand gives ``c0 = p0``,
    ``c1 = v0``, ``c2 = a0/2`` and, with ``d = p1 - p0``,
    ``c3 = (20 d - 12 v0 T - 3 a0 T²)/(2T³)``, ``c4 = (-30 d + 16 v0 T + 3 a0 T²)/(2T⁴)``,
    ``c5 = (12 d - 6 v0 T - a0 T²)/(2T⁵)``: the swing re-solves this every tick while the
    target moves, and plain floats are far cheaper than a linear solve.
    """
    d, vT, aT2 = p1 - p0, v0 * T, a0 * T * T
    T3 = 2.0 * T * T * T
    return (p0, v0, 0.5 * a0, (20.0 * d - 12.0 * vT - 3.0 * aT2) / T3,
            (-30.0 * d + 16.0 * vT + 3.0 * aT2) / (T3 * T),
            (12.0 * d - 6.0 * vT - aT2) / (T3 * T * T))


def polynomial_state(coeffs, tau: float) -> tuple[float, float, float]:
    """Value, first and second derivative of ``Σ c_i τ^i`` (3.2) at ``tau`` (Horner's
    scheme run for the polynomial and its two derivatives at once; ``coeffs`` ascending)."""
    p = v = a = 0.0
    for c in reversed(coeffs):
        a = a * tau + v
        v = v * tau + p
        p = p * tau + c
    return p, v, 2.0 * a


class SwingTrajectory:
    """Pose reference of one swing from lift-off ``t0`` to touch-down ``t1`` [s].

    Args:
        start, target: lift-off and touch-down positions of F [m].
        yaw_start, yaw_target: yaw of the foot at lift-off and touch-down [rad].
        t0, t1: lift-off and touch-down times [s], ``t1 > t0``.
        clearance: height of F at mid-swing above the higher of the two footholds (and of
            ``passing_height``) [m].
        lift_fraction, land_fraction: shares [-] of the swing time at its start and end in
            which x and y rest (sum < 1).
        passing_height: height [m] of the ground the swing passes over (the stance
            foothold's), None: only the two footholds count.
    """

    def __init__(self, start, target, yaw_start: float, yaw_target: float, t0: float,
                 t1: float, clearance: float = 0.08, lift_fraction: float = 0.0,
                 land_fraction: float = 0.0, passing_height: float | None = None):
        start = as_finite_array("start", start, (3,))
        target = as_finite_array("target", target, (3,))
        check_positive("swing duration t1 - t0", t1 - t0)
        check_nonnegative("lift_fraction", lift_fraction)
        check_nonnegative("land_fraction", land_fraction)
        if lift_fraction + land_fraction >= 1.0:
            raise ConfigError(f"lift_fraction + land_fraction = "
                              f"{lift_fraction + land_fraction!r} must be < 1")
        self.start, self.target = start, target
        self.t0, self.t1 = float(t0), float(t1)
        self.clearance = float(clearance)
        self.passing_height = None if passing_height is None else float(passing_height)
        self.apex = self._apex(start[2], target[2])
        T = self.t1 - self.t0
        self.t_lift = self.t0 + float(lift_fraction) * T
        self.t_land = self.t1 - float(land_fraction) * T
        # quaternion waypoint trajectory (3.25–3.30) when the foot turns; a constant
        # orientation (what that trajectory reduces to) when it does not
        self._start_quaternion = yaw_quaternion(yaw_start)
        self.orientation = None if abs(wrap_angle(yaw_target - yaw_start)) < 1e-12 else \
            QuaternionTrajectory([t0, t1], [self._start_quaternion, yaw_quaternion(yaw_target)])
        self._solve_xy(self.t_lift, start, _ZERO3, _ZERO3, target, self.t_land)
        self._set_z(self.t0, start[2], 0.0, 0.0, target[2], z_mid=True)

    def _apex(self, z_start: float, z_target: float) -> float:
        heights = [z_start, z_target]
        if self.passing_height is not None:
            heights.append(self.passing_height)
        return max(heights) + self.clearance

    @property
    def t_mid(self) -> float:
        """Mid-swing time [s] of the clearance condition."""
        return 0.5 * (self.t0 + self.t1)

    def _solve_xy(self, ts, p, v, a, target, te):
        T = te - ts
        self.t_xy, self.t_xy_end = ts, te
        self.c_x = quintic_to_rest(float(p[0]), float(v[0]), float(a[0]), float(target[0]), T)
        self.c_y = quintic_to_rest(float(p[1]), float(v[1]), float(a[1]), float(target[1]), T)

    def _set_z(self, ts, z, vz, az, z_target, z_mid: bool):
        T = self.t1 - ts
        rows = [(0.0, 0, z), (0.0, 1, vz), (0.0, 2, az),
                (T, 0, z_target), (T, 1, 0.0), (T, 2, 0.0)]
        if z_mid:
            rows.append((self.t_mid - ts, 0, self.apex))
        self.t_z = ts
        self.c_z = tuple(solve_polynomial(rows, 6 if z_mid else 5).tolist())

    def state(self, t: float) -> tuple[list, list, list]:
        """Position [m], velocity [m/s], acceleration [m/s²] of F at ``t`` as three lists
        of floats (held outside ``[t0, t1]``; x and y also outside ``[t_xy, t_xy_end]``)."""
        if t <= self.t0:
            return self.start.tolist(), [0.0] * 3, [0.0] * 3
        if t >= self.t1:
            return self.target.tolist(), [0.0] * 3, [0.0] * 3
        if t < self.t_xy:
            x, y = (self.start[0], 0.0, 0.0), (self.start[1], 0.0, 0.0)
        elif t >= self.t_xy_end:
            x, y = (self.target[0], 0.0, 0.0), (self.target[1], 0.0, 0.0)
        else:
            tau = t - self.t_xy
            x, y = polynomial_state(self.c_x, tau), polynomial_state(self.c_y, tau)
        z = polynomial_state(self.c_z, t - self.t_z)
        return [float(x[0]), float(y[0]), z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]

    def position(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position [m], velocity [m/s], acceleration [m/s²] of F at ``t`` (held outside)."""
        return tuple(np.array(row) for row in self.state(t))

    def rotation(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Quaternion ``[w, x, y, z]``, ``ω_WF`` [rad/s] and ``ω̇_WF`` [rad/s²] at ``t``."""
        if self.orientation is None:
            return self._start_quaternion.copy(), np.zeros(3), np.zeros(3)
        q, qd, qdd = self.orientation(t)
        return q, angular_velocity(q, qd), angular_acceleration(q, qd, qdd)

    def rotation_row(self, t: float) -> list:
        """``[ζ (4), ω_WF (3), ω̇_WF (3)]`` at ``t`` as 10 floats (:meth:`rotation`)."""
        if self.orientation is None:
            return self._start_quaternion.tolist() + [0.0] * 6
        q, w, wd = self.rotation(t)
        return q.tolist() + w.tolist() + wd.tolist()

    def resolve(self, t: float, target) -> SwingTrajectory:
        """A copy heading for ``target`` [m] from the current reference state at ``t`` [s].

        Requires ``t0 <= t < t1``; x and y are re-solved (before lift-off of the horizontal
        motion: from rest at ``t_lift``; later from the current state, arriving at
        ``max(t_land, t + (t1 - t)/2)`` so a late change keeps half the remaining time), z
        only if the target height changed (with the clearance condition while ``t < t_mid``).
        """
        target = as_finite_array("target", target, (3,))
        if not self.t0 <= t < self.t1:
            raise ValueError(f"t={t!r} must lie in [t0, t1) = [{self.t0}, {self.t1})")
        return self._resolve(t, target)

    def _resolve(self, t: float, target: np.ndarray) -> SwingTrajectory:
        """:meth:`resolve` without its checks (the planner's every-tick call)."""
        p, v, a = self.state(t)
        new = object.__new__(SwingTrajectory)
        new.__dict__.update(self.__dict__)
        new.target = target
        if t < self.t_lift:
            new._solve_xy(self.t_lift, self.start, _ZERO3, _ZERO3, target, self.t_land)
        else:
            new._solve_xy(t, p, v, a, target, max(self.t_land, t + 0.5 * (self.t1 - t)))
        if target[2] != self.target[2]:
            new.apex = new._apex(self.start[2], target[2])
            new._set_z(t, p[2], v[2], a[2], target[2], z_mid=t < self.t_mid)
        return new


@dataclass
class FootReference:
    """Reference of one foot's sole frame F (world frame).

    Attributes:
        position: ``p_WF`` [m]; quaternion: ``[w, x, y, z]`` of ``R_WF``.
        V_WF: spatial velocity ``[ω; v]`` (6,) [rad/s, m/s].
        A_WF: spatial acceleration ``[ω̇; a]`` (6,) [rad/s², m/s²].
        in_contact: the foot stands (zero velocity and acceleration).
    """

    position: np.ndarray
    quaternion: np.ndarray
    V_WF: np.ndarray
    A_WF: np.ndarray
    in_contact: bool

    @property
    def X_WF(self) -> RigidTransform:
        """Pose of F in W."""
        return RigidTransform(Quaternion(self.quaternion), self.position)

    def to_wbc_vector(self) -> np.ndarray:
        """(19,) ``[p, ζ, v, ω, a, ω̇]``, the order of ``loco_drake.wbc.controller``."""
        V, A = self.V_WF, self.A_WF
        return np.concatenate([self.position, self.quaternion, V[3:], V[:3], A[3:], A[:3]])

    @classmethod
    def from_row(cls, row, in_contact: bool) -> FootReference:
        """The reference of a 19-float row ``[p, ζ, v, ω, a, ω̇]`` (:meth:`to_wbc_vector`)."""
        return cls(np.array(row[0:3]), np.array(row[3:7]), np.array(row[10:13] + row[7:10]),
                   np.array(row[16:19] + row[13:16]), bool(in_contact))


@dataclass
class FootReferences:
    """References of both sole frames: ``left``, ``right`` (:class:`FootReference`)."""

    left: FootReference
    right: FootReference

    def to_wbc_array(self) -> np.ndarray:
        """(2, 19) rows ``[p, ζ, v, ω, a, ω̇]`` (left, right) for the whole-body controller."""
        return np.stack([self.left.to_wbc_vector(), self.right.to_wbc_vector()])

    def torso(self) -> TorsoReference:
        """Torso reference from the two feet's yaw (note after 4.25)."""
        return torso_reference(self.left, self.right)


@dataclass
class TorsoReference:
    """Upright torso orientation ``[w, x, y, z]``, ``ω`` [rad/s] and ``ω̇`` [rad/s²] (world)."""

    quaternion: np.ndarray
    angular_velocity: np.ndarray
    angular_acceleration: np.ndarray

    def to_wbc_vector(self) -> np.ndarray:
        """(7,) ``[ζ; ω]``, the torso reference of ``loco_drake.wbc.controller``."""
        return np.concatenate([self.quaternion, self.angular_velocity])


def _yaw_of(q) -> float:
    w, x, y, z = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def _torso(q_left, q_right, rate_left, rate_right, acc_left, acc_right):
    """``(yaw, rate, acc)`` of the torso: the mean yaw of the feet (angle-wrapped) with the
    mean yaw rate [rad/s] and acceleration [rad/s²] (note after 4.25)."""
    yaw = mean_yaw(_yaw_of(q_left), _yaw_of(q_right))
    return yaw, 0.5 * (rate_left + rate_right), 0.5 * (acc_left + acc_right)


def torso_reference(left: FootReference, right: FootReference) -> TorsoReference:
    """Mean yaw of the feet (angle-wrapped) with the mean yaw rate and acceleration."""
    yaw, rate, acc = _torso(left.quaternion, right.quaternion, left.V_WF[2], right.V_WF[2],
                            left.A_WF[2], right.A_WF[2])
    return TorsoReference(yaw_quaternion(yaw), np.array([0.0, 0.0, rate]),
                          np.array([0.0, 0.0, acc]))


def torso_row(left_row, right_row) -> list:
    """:func:`torso_reference` of two 19-float foot rows, as ``[ζ; ω]`` (7 floats)."""
    yaw, rate, _acc = _torso(left_row[3:7], right_row[3:7], left_row[12], right_row[12],
                             left_row[18], right_row[18])
    return [math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw), 0.0, 0.0, rate]


def stance_row(foothold, yaw: float) -> list:
    """Row ``[p, ζ, v, ω, a, ω̇]`` (19 floats) of a foot at rest on ``foothold`` [m] with
    ``yaw`` [rad]."""
    return [*foothold, math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw)] + [0.0] * 12


def swing_row(trajectory: SwingTrajectory, t: float) -> list:
    """Row ``[p, ζ, v, ω, a, ω̇]`` (19 floats) of the swing foot at ``t`` [s]."""
    p, v, a = trajectory.state(t)
    r = trajectory.rotation_row(t)
    return p + r[0:4] + v + r[4:7] + a + r[7:10]


def stance_reference(foothold, yaw: float) -> FootReference:
    """A foot at rest on ``foothold`` [m] with ``yaw`` [rad]."""
    return FootReference.from_row(stance_row(np.asarray(foothold, dtype=float).tolist(),
                                             float(yaw)), True)


def swing_reference(trajectory: SwingTrajectory, t: float) -> FootReference:
    """The swing foot's reference at ``t`` [s]."""
    return FootReference.from_row(swing_row(trajectory, t), False)


@dataclass(frozen=True)
class SwingParams:
    """Swing-foot planning parameters.

    Attributes:
        clearance: mid-swing height above the higher foothold [m].
        min_resolve_time: no re-solve closer than this to touch-down [s].
        resolve_tolerance: target moves below this are ignored [m].
        step_lift_fraction: on a step whose footholds differ in height by more than
            ``level_tolerance``, the share of the swing time [-] during which the foot only
            rises before it moves horizontally (so the toe clears the riser ahead).
        step_land_fraction: on such a step, the share of the swing time [-] at its end in
            which the foot only descends (so the heel clears the edge behind the tread).
        level_tolerance: height change [m] up to which a step counts as level: level steps
            move horizontally over the whole swing (4.14).
    """

    clearance: float = 0.08
    min_resolve_time: float = 0.01
    resolve_tolerance: float = 1e-6
    step_lift_fraction: float = 0.2
    step_land_fraction: float = 0.25
    level_tolerance: float = 0.02

    def __post_init__(self):
        check_positive("clearance", self.clearance)
        check_positive("min_resolve_time", self.min_resolve_time)
        check_positive("resolve_tolerance", self.resolve_tolerance)
        check_nonnegative("step_lift_fraction", self.step_lift_fraction)
        check_nonnegative("step_land_fraction", self.step_land_fraction)
        check_nonnegative("level_tolerance", self.level_tolerance)
        total = self.step_lift_fraction + self.step_land_fraction
        if total >= 1.0:
            raise ConfigError(f"step_lift_fraction + step_land_fraction = {total!r} must be < 1")

    def fractions(self, *heights: float) -> tuple[float, float]:
        """``(lift_fraction, land_fraction)`` [-] of a swing over footholds of ``heights``
        [m] (lift-off, stance, touch-down)."""
        if max(heights) - min(heights) <= self.level_tolerance:
            return 0.0, 0.0
        return self.step_lift_fraction, self.step_land_fraction


class FootTrajectoryPlanner:
    """Creates, re-solves and samples swing trajectories along a footstep plan.

    Stateless: the current :class:`SwingTrajectory` (or ``None``) is passed in and out.
    """

    def __init__(self, params: SwingParams | None = None):
        self.params = SwingParams() if params is None else params

    def update(self, plan: FootstepPlan, footholds, t: float, swing):
        """The swing trajectory for ``t`` [s]: new at a new swing, re-solved when the target
        ``footholds[k+1]`` moved, ``None`` in double support.

        Returns:
            ``(trajectory or None, step index of the swing or -1)``.
        """
        k = swing_step(plan, t)
        if k < 0:
            return None, -1
        F = np.asarray(footholds, dtype=float)
        target = F[k + 1]
        trajectory, step = swing if swing is not None else (None, -1)
        if trajectory is None or step != k:
            lift, land = self.params.fractions(F[k - 1][2], F[k][2], target[2])
            trajectory = SwingTrajectory(F[k - 1], target, plan.yaws[k - 1], plan.yaws[k + 1],
                                         liftoff_time(plan, k), touchdown_time(plan, k),
                                         self.params.clearance, lift, land, F[k][2])
        elif t < trajectory.t1 - self.params.min_resolve_time:
            dx, dy, dz = (target - trajectory.target).tolist()
            if math.sqrt(dx * dx + dy * dy + dz * dz) > self.params.resolve_tolerance:
                # a finite copy (the footholds come from a checked plan and the planner)
                trajectory = trajectory._resolve(max(t, trajectory.t0), target.copy())
        return trajectory, k

    def reference_rows(self, plan: FootstepPlan, footholds, t: float, swing):
        """Both feet's references at ``t`` [s] given the swing state from :meth:`update`.

        Returns:
            ``(left_row, right_row, left_in_contact, right_in_contact)``, each row the 19
            floats ``[p, ζ, v, ω, a, ω̇]`` of :meth:`FootReference.to_wbc_vector`.
        """
        trajectory, step = swing if swing is not None else (None, -1)
        k = plan.step_index(t)
        k_swing = swing_step(plan, t)
        other = 1 if k == 0 else k - 1  # the swinging foot is mapped to its lift-off foothold
        rows, contact = {}, {}
        for j in (k, other):
            side = plan.sides[j]
            swinging = k_swing >= 0 and j == other
            if swinging and trajectory is not None and step == k_swing:
                rows[side] = swing_row(trajectory, t)
            else:
                rows[side] = stance_row(footholds[j].tolist(), float(plan.yaws[j]))
            contact[side] = not swinging
        return rows[LEFT], rows[RIGHT], contact[LEFT], contact[RIGHT]

    def references(self, plan: FootstepPlan, footholds, t: float, swing) -> FootReferences:
        """Both feet's references at ``t`` [s] given the swing state from :meth:`update`."""
        left, right, left_contact, right_contact = self.reference_rows(
            plan, np.asarray(footholds, dtype=float), t, swing)
        return FootReferences(FootReference.from_row(left, left_contact),
                              FootReference.from_row(right, right_contact))
