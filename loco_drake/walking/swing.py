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
from loco_drake.tools.polynomials import polyval, solve_polynomial
from loco_drake.tools.quaternions import (
    QuaternionTrajectory,
    angular_acceleration,
    angular_velocity,
)
from loco_drake.tools.validation import as_finite_array, check_nonnegative, check_positive
from loco_drake.walking.footsteps import LEFT, RIGHT, FootstepPlan
from loco_drake.walking.gait import (
    foothold_indices,
    gait_phase,
    liftoff_time,
    touchdown_time,
)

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


def _axis(coeffs, tau):
    return tuple(polyval(coeffs, tau, d) for d in range(3))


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
        self.c_xy = solve_polynomial(
            [(0.0, 0, p[:2]), (0.0, 1, v[:2]), (0.0, 2, a[:2]),
             (T, 0, target[:2]), (T, 1, (0.0, 0.0)), (T, 2, (0.0, 0.0))], 5)

    def _set_z(self, ts, z, vz, az, z_target, z_mid: bool):
        T = self.t1 - ts
        rows = [(0.0, 0, z), (0.0, 1, vz), (0.0, 2, az),
                (T, 0, z_target), (T, 1, 0.0), (T, 2, 0.0)]
        if z_mid:
            rows.append((self.t_mid - ts, 0, self.apex))
        self.t_z = ts
        self.c_z = solve_polynomial(rows, 6 if z_mid else 5)

    def _xy(self, t: float):
        if t < self.t_xy:
            return self.start[:2], (0.0, 0.0), (0.0, 0.0)
        if t >= self.t_xy_end:
            return self.target[:2], (0.0, 0.0), (0.0, 0.0)
        return _axis(self.c_xy, t - self.t_xy)

    def position(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position [m], velocity [m/s], acceleration [m/s²] of F at ``t`` (held outside)."""
        if t <= self.t0:
            return self.start.copy(), _ZERO3.copy(), _ZERO3.copy()
        if t >= self.t1:
            return self.target.copy(), _ZERO3.copy(), _ZERO3.copy()
        xy = self._xy(t)
        z = _axis(self.c_z, t - self.t_z)
        return tuple(np.array([xy[d][0], xy[d][1], z[d]]) for d in range(3))

    def rotation(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Quaternion ``[w, x, y, z]``, ``ω_WF`` [rad/s] and ``ω̇_WF`` [rad/s²] at ``t``."""
        if self.orientation is None:
            return self._start_quaternion.copy(), np.zeros(3), np.zeros(3)
        q, qd, qdd = self.orientation(t)
        return q, angular_velocity(q, qd), angular_acceleration(q, qd, qdd)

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
        p, v, a = self.position(t)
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


def torso_reference(left: FootReference, right: FootReference) -> TorsoReference:
    """Mean yaw of the feet (angle-wrapped) with the mean yaw rate and acceleration."""
    yaw = mean_yaw(_yaw_of(left.quaternion), _yaw_of(right.quaternion))
    rate = 0.5 * (left.V_WF[2] + right.V_WF[2])
    acc = 0.5 * (left.A_WF[2] + right.A_WF[2])
    return TorsoReference(yaw_quaternion(yaw), np.array([0.0, 0.0, rate]),
                          np.array([0.0, 0.0, acc]))


def stance_reference(foothold, yaw: float) -> FootReference:
    """A foot at rest on ``foothold`` [m] with ``yaw`` [rad]."""
    return FootReference(np.array(foothold, dtype=float), yaw_quaternion(yaw), np.zeros(6),
                         np.zeros(6), True)


def swing_reference(trajectory: SwingTrajectory, t: float) -> FootReference:
    """The swing foot's reference at ``t`` [s]."""
    p, v, a = trajectory.position(t)
    q, w, wd = trajectory.rotation(t)
    return FootReference(p, q, np.concatenate([w, v]), np.concatenate([wd, a]), False)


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
        g = gait_phase(plan, t)
        if not g.is_single_support:
            return None, -1
        k = g.step_index
        F = np.asarray(footholds, dtype=float)
        target = F[k + 1]
        trajectory, step = swing if swing is not None else (None, -1)
        if trajectory is None or step != k:
            lift, land = self.params.fractions(F[k - 1][2], F[k][2], target[2])
            trajectory = SwingTrajectory(F[k - 1], target, plan.yaws[k - 1], plan.yaws[k + 1],
                                         liftoff_time(plan, k), touchdown_time(plan, k),
                                         self.params.clearance, lift, land, F[k][2])
        elif (np.linalg.norm(target - trajectory.target) > self.params.resolve_tolerance
              and t < trajectory.t1 - self.params.min_resolve_time):
            trajectory = trajectory.resolve(max(t, trajectory.t0), target)
        return trajectory, k

    def references(self, plan: FootstepPlan, footholds, t: float, swing) -> FootReferences:
        """Both feet's references at ``t`` [s] given the swing state from :meth:`update`."""
        F = np.asarray(footholds, dtype=float)
        refs = {}
        trajectory, step = swing if swing is not None else (None, -1)
        g = gait_phase(plan, t)
        for side, j in foothold_indices(plan, t).items():
            swinging = g.is_single_support and side == g.swing_side
            if swinging and trajectory is not None and step == g.step_index:
                refs[side] = swing_reference(trajectory, t)
            else:
                refs[side] = stance_reference(F[j], plan.yaws[j])
                refs[side].in_contact = not swinging
        return FootReferences(refs[LEFT], refs[RIGHT])
