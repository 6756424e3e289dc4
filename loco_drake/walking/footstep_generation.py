"""Footstep plans for the whole-body walking scenarios, with reach and crossing checks.

Footholds are sole centres on the ground [m] with the feet's yaw [rad] (the foot's x axis
points along ``[cos ψ, sin ψ]``).  Every generator follows the conventions of
:mod:`loco_drake.walking.gait`: ``footholds[0:2]`` are the initial feet, side by side, and
the last two footholds are the final feet, side by side.  Generators place a foot at
``±step_width/2`` across a walking frame ``(x, y, ψ)`` [m, m, rad] per foothold
(:func:`footholds_from_frames`); the frames differ per scenario:

- :func:`straight_walk` / :func:`long_step_walk`: frames ``step_length`` apart on a line.
- :func:`curved_walk`: frames on a circular arc (turning while walking).
- :func:`turn_in_place`: a fixed frame turning; the foot on the turning side opens the turn
  and the other foot closes it, so the feet never cross.
- :func:`stairs_walk`: one foothold per tread on stairs of the given height changes
  (Fig. 5.12 by default), with the matching :class:`~loco_drake.world.terrain.Terrain`.
- :func:`velocity_walk`: frames integrated from a walking-velocity command
  ``(v_x, v_y, ω_z)(t)`` in the walking frame, each foothold clamped to the reach.

:func:`validate_footsteps` rejects NaN, crossed feet and steps beyond ``max_step_length``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import (
    as_finite_array,
    check_nonnegative,
    check_positive,
    short_repr,
)
from loco_drake.walking.footsteps import LEFT, RIGHT, FootstepPlan

#: Height differences between consecutive treads of the stairs in Fig. 5.12 [m].
FIG_5_12_HEIGHT_CHANGES = (0.12, 0.12, 0.12, -0.12, -0.12, -0.12, 0.10, 0.05, 0.03, -0.18)


@dataclass(frozen=True)
class FootstepLimits:
    """Kinematic limits of consecutive footholds.

    Attributes:
        max_step_length: largest distance between consecutive footholds [m].
        min_step_width: smallest lateral distance of a foothold from the previous one, measured
            in that (stance) foot's frame on the foot's own side [m]; keeps the feet from
            crossing or colliding.
        max_step_width: largest such lateral distance [m].
    """

    max_step_length: float = 0.75
    min_step_width: float = 0.12
    max_step_width: float = 0.5

    def __post_init__(self):
        check_positive("max_step_length", self.max_step_length)
        check_nonnegative("min_step_width", self.min_step_width)
        check_positive("max_step_width", self.max_step_width)
        if self.max_step_width <= self.min_step_width:
            raise ConfigError(
                f"max_step_width={self.max_step_width!r} must be > "
                f"min_step_width={self.min_step_width!r}"
            )

    @classmethod
    def from_robot(cls, config) -> FootstepLimits:
        """Limits scaled from a :class:`~loco_drake.robots.RobotConfig`.

        ``max_step_length = 0.9 l_leg``, ``min_step_width`` = sole width + 0.02 m,
        ``max_step_width = 0.6 l_leg``.
        """
        corners = config.sole_corners_array
        width = float(corners[:, 1].max() - corners[:, 1].min())
        return cls(0.9 * config.leg_length, width + 0.02, 0.6 * config.leg_length)


def _rot(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def _lateral(side: str, step_width: float) -> float:
    return 0.5 * step_width if side == LEFT else -0.5 * step_width


def _check_count(name: str, value, minimum: int) -> int:
    """``value`` if it is an integer (not a bool) >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ConfigError(f"{name}={short_repr(value)} must be an integer >= {minimum}")
    return int(value)


def _check_finite(name: str, value) -> None:
    """Raise unless ``value`` is a finite number."""
    as_finite_array(name, value, ())


def _check_sides(sides, count: int | None = None) -> tuple:
    """``sides`` as a tuple of ``"left"``/``"right"`` (of length ``count`` if given)."""
    try:
        sides = tuple(sides)
    except TypeError as exc:
        raise ConfigError(
            f"sides={short_repr(sides)} must be a sequence of 'left'/'right'"
        ) from exc
    if count is not None and len(sides) != count:
        raise ConfigError(f"sides has {len(sides)} entries for {count} frames")
    for k, side in enumerate(sides):
        if side not in (LEFT, RIGHT):
            raise ConfigError(f"sides[{k}]={short_repr(side)} must be 'left' or 'right'")
    return sides


def _check_limits(limits) -> None:
    if not isinstance(limits, FootstepLimits):
        raise ConfigError(f"limits={short_repr(limits)} must be a FootstepLimits")


def _check_callable(name: str, fn) -> None:
    if not callable(fn):
        raise ConfigError(f"{name}={short_repr(fn)} must be callable")


def _heights(height_fn, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``height_fn(x, y)`` [m] as a finite (len(x),) array (a scalar is broadcast)."""
    _check_callable("height_fn", height_fn)
    try:
        z = np.broadcast_to(np.asarray(height_fn(x, y), dtype=float), (len(x),))
    except (TypeError, ValueError) as exc:
        raise ConfigError(
            f"height_fn must return a number or {len(x)} heights for {len(x)} points"
        ) from exc
    if not np.isfinite(z).all():
        raise ConfigError(f"height_fn returned {short_repr(z)}: heights must be finite")
    return z


def alternating_sides(num_steps: int, first_side: str = LEFT) -> tuple:
    """``num_steps`` sides alternating from ``first_side``."""
    _check_count("num_steps", num_steps, 0)
    if first_side not in (LEFT, RIGHT):
        raise ConfigError(f"first_side={short_repr(first_side)} must be 'left' or 'right'")
    other = RIGHT if first_side == LEFT else LEFT
    return tuple(first_side if k % 2 == 0 else other for k in range(num_steps))


def footholds_from_frames(frames, sides, step_width: float, height_fn=None):
    """Feet at ``±step_width/2`` across walking frames ``(x, y, ψ)``; z from ``height_fn``.

    Returns:
        ``(footholds (K, 3) [m], yaws (K,) [rad])``.
    """
    frames = as_finite_array("frames", frames, (None, 3))
    check_positive("step_width", step_width)
    sides = _check_sides(sides, len(frames))
    lat = np.array([_lateral(s, step_width) for s in sides])
    yaw = frames[:, 2]
    xy = frames[:, :2] + lat[:, None] * np.column_stack([-np.sin(yaw), np.cos(yaw)])
    z = np.zeros(len(xy)) if height_fn is None else _heights(height_fn, xy[:, 0], xy[:, 1])
    return np.column_stack([xy, np.broadcast_to(z, (len(xy),))]), yaw.copy()


def frame_of_foothold(foothold, yaw: float, side: str, step_width: float) -> np.ndarray:
    """Walking frame ``(x, y, ψ)`` whose foot on ``side`` stands on ``foothold``."""
    lat = _lateral(side, step_width)
    return np.array([foothold[0] + lat * math.sin(yaw), foothold[1] - lat * math.cos(yaw), yaw])


def clamp_foothold(stance, stance_yaw: float, target, side: str, limits: FootstepLimits):
    """Clamp ``target`` [m] (side ``side``) to the reach of the stance foot at ``stance``.

    In the stance foot's frame the lateral offset is clipped to
    ``[min_step_width, max_step_width]`` on the target's side (no crossing has priority),
    then the forward offset is shortened so that the distance stays within
    ``max_step_length``.  Only x and y change; z is kept.
    """
    # plain floats: the walking planner clamps its adjusted foothold every control tick
    if side != LEFT and side != RIGHT:
        raise ConfigError(f"side={short_repr(side)} must be 'left' or 'right'")
    if not isinstance(limits, FootstepLimits):
        _check_limits(limits)
    try:
        stance_xyz = np.asarray(stance, dtype=float)
        target_xyz = np.asarray(target, dtype=float)
        c, s = math.cos(stance_yaw), math.sin(stance_yaw)
        ok = stance_xyz.shape == target_xyz.shape == (3,)
    except (TypeError, ValueError):
        ok = False
    if not ok:
        _check_clamp_inputs(stance, stance_yaw, target)
        raise ConfigError(f"stance_yaw={short_repr(stance_yaw)} is not a number")
    sx, sy, sz = stance_xyz.tolist()
    tx, ty, tz = target_xyz.tolist()
    ex, ey = tx - sx, ty - sy
    forward, lateral = c * ex + s * ey, -s * ex + c * ey  # R(ψ)ᵀ (target - stance)
    sign = 1.0 if side == LEFT else -1.0
    lateral = sign * min(max(sign * lateral, limits.min_step_width), limits.max_step_width)
    dz = tz - sz
    reach_sq = max(limits.max_step_length**2 - dz * dz, 0.0)
    dx_max = math.sqrt(max(reach_sq - lateral * lateral, 0.0))
    forward = min(max(forward, -dx_max), dx_max)
    x, y = sx + c * forward - s * lateral, sy + s * forward + c * lateral
    if not math.isfinite(x + y + tz):
        _check_clamp_inputs(stance, stance_yaw, target)
        raise ConfigError(f"clamp_foothold overflowed for stance={stance!r}, target={target!r}")
    return np.array([x, y, tz])


def _check_clamp_inputs(stance, stance_yaw, target) -> None:
    as_finite_array("stance", stance, (3,))
    _check_finite("stance_yaw", stance_yaw)
    as_finite_array("target", target, (3,))


def validate_footsteps(footholds, sides, yaws=None, limits: FootstepLimits | None = None):
    """Raise :class:`ConfigError` naming the first bad step; return ``(footholds, yaws)``.

    Checks per step ``k``: finite foothold and yaw; foothold ``k`` on its own side of foot
    ``k-1`` (lateral offset ≥ ``min_step_width`` in the frame of foot ``k-1``); distance to
    foothold ``k-1`` ≤ ``max_step_length``; sides alternate.
    """
    limits = FootstepLimits() if limits is None else limits
    _check_limits(limits)
    try:
        F = np.asarray(footholds, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"footholds={short_repr(footholds)} is not an array of numbers") from exc
    if F.ndim != 2 or F.shape[1] != 3:
        raise ConfigError(f"footholds has shape {F.shape}, expected (K, 3)")
    try:
        Y = np.zeros(len(F)) if yaws is None else np.asarray(yaws, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"yaws={short_repr(yaws)} is not an array of numbers") from exc
    if isinstance(sides, str) or not hasattr(sides, "__len__"):
        raise ConfigError(f"sides={short_repr(sides)} must be a sequence of 'left'/'right'")
    if len(sides) != len(F) or len(Y) != len(F):
        raise ConfigError(f"{len(F)} footholds need as many sides and yaws, got "
                          f"{len(sides)} and {len(Y)}")
    for k in range(len(F)):
        if not np.all(np.isfinite(F[k])):
            raise ConfigError(f"footholds[{k}]={F[k].tolist()!r} is not finite")
        if not math.isfinite(Y[k]):
            raise ConfigError(f"yaws[{k}]={Y[k]!r} is not finite")
        if sides[k] not in (LEFT, RIGHT):
            raise ConfigError(f"sides[{k}]={short_repr(sides[k])} must be 'left' or 'right'")
        if k == 0:
            continue
        if sides[k] == sides[k - 1]:
            raise ConfigError(f"sides[{k}]={sides[k]!r} repeats sides[{k - 1}]")
        _check_pair(F, Y, sides, k, limits)
    return F, Y


def _check_pair(F, Y, sides, k, limits):
    lateral = float((_rot(Y[k - 1]).T @ (F[k, :2] - F[k - 1, :2]))[1])
    sign = 1.0 if sides[k] == LEFT else -1.0
    if sign * lateral < limits.min_step_width - 1e-9:
        raise ConfigError(
            f"footholds[{k}]={F[k].round(4).tolist()!r} ({sides[k]}) crosses the stance foot "
            f"footholds[{k - 1}]: lateral offset {lateral:+.3f} m in its frame, needs "
            f"{'>=' if sign > 0 else '<='} {sign * limits.min_step_width:+.3f} m"
        )
    dist = float(np.linalg.norm(F[k] - F[k - 1]))
    if dist > limits.max_step_length + 1e-9:
        raise ConfigError(
            f"footholds[{k}]={F[k].round(4).tolist()!r} is {dist:.3f} m from footholds[{k - 1}]"
            f": beyond max_step_length={limits.max_step_length!r}"
        )


def make_plan(footholds, sides, yaws, step_time: float = 0.8, double_support_time: float = 0.2,
              start_time: float = 0.0, limits: FootstepLimits | None = None) -> FootstepPlan:
    """Validate (:func:`validate_footsteps`) and build the :class:`FootstepPlan`."""
    F, Y = validate_footsteps(footholds, sides, yaws, limits)
    return FootstepPlan(F, tuple(sides), step_time, yaws=Y,
                        double_support_time=double_support_time, start_time=start_time)


def _along(num_steps: int) -> np.ndarray:
    """Progress index per foothold: 0, 0, 1, 2, …, K-3, K-3 (side-by-side start and end)."""
    _check_count("num_steps", num_steps, 3)
    return np.clip(np.arange(num_steps) - 1, 0, num_steps - 3).astype(float)


def straight_walk(num_steps: int = 10, step_length: float = 0.3, step_width: float = 0.2,
                  heading: float = 0.0, start=(0.0, 0.0), first_side: str = LEFT,
                  height_fn=None, limits=None, **timing) -> FootstepPlan:
    """Straight walk: footholds ``step_length`` [m] apart along ``heading`` [rad].

    ``timing``: ``step_time``, ``double_support_time``, ``start_time`` of :func:`make_plan`.
    """
    _check_finite("step_length", step_length)
    _check_finite("heading", heading)
    as_finite_array("start", start, (2,))
    s = _along(num_steps) * step_length
    fwd = np.array([math.cos(heading), math.sin(heading)])
    frames = np.column_stack([np.asarray(start) + s[:, None] * fwd,
                              np.full(num_steps, heading)])
    sides = alternating_sides(num_steps, first_side)
    F, Y = footholds_from_frames(frames, sides, step_width, height_fn)
    return make_plan(F, sides, Y, limits=limits, **timing)


def long_step_walk(step_length: float = 0.6, num_steps: int = 8, **kwargs) -> FootstepPlan:
    """Straight walk with long steps (Atlas reached 0.7 m, §5.4.2); see :func:`straight_walk`."""
    return straight_walk(num_steps=num_steps, step_length=step_length, **kwargs)


def curved_walk(num_steps: int = 12, step_length: float = 0.25, radius: float = 1.5,
                step_width: float = 0.2, heading: float = 0.0, start=(0.0, 0.0),
                height_fn=None, limits=None, **timing) -> FootstepPlan:
    """Walk on a circular arc of ``radius`` [m] (> 0 turns left, < 0 right).

    Frames are ``step_length`` [m] of arc apart; the foot yaw is the arc's heading.  The
    foot on the inside of the turn starts.
    """
    _check_finite("radius", radius)
    if radius == 0.0:
        raise ConfigError(f"radius={radius!r} must be finite and non-zero")
    _check_finite("step_length", step_length)
    _check_finite("heading", heading)
    as_finite_array("start", start, (2,))
    s = _along(num_steps) * step_length
    psi = heading + s / radius
    centre = np.asarray(start, dtype=float) + radius * np.array(
        [-math.sin(heading), math.cos(heading)])
    xy = centre - radius * np.column_stack([-np.sin(psi), np.cos(psi)])
    sides = alternating_sides(num_steps, LEFT if radius > 0 else RIGHT)
    F, Y = footholds_from_frames(np.column_stack([xy, psi]), sides, step_width, height_fn)
    return make_plan(F, sides, Y, limits=limits, **timing)


def turn_in_place(num_steps: int = 10, yaw_per_step: float = math.radians(20.0),
                  step_width: float = 0.2, heading: float = 0.0, start=(0.0, 0.0),
                  height_fn=None, limits=None, **timing) -> FootstepPlan:
    """Turn on the spot by ``yaw_per_step`` [rad] per pair of steps (> 0: left).

    The foot on the turning side opens (turns by ``yaw_per_step``) and the other closes
    (same yaw), so consecutive yaws differ by at most ``|yaw_per_step|``.
    """
    _check_count("num_steps", num_steps, 2)
    _check_finite("yaw_per_step", yaw_per_step)
    _check_finite("heading", heading)
    as_finite_array("start", start, (2,))
    k = np.arange(num_steps)
    turns = np.where(k >= 2, (k - 2) // 2 + 1, 0).astype(float)
    turns[-1] = turns[-2]
    psi = heading + turns * yaw_per_step
    frames = np.column_stack([np.tile(np.asarray(start, float), (num_steps, 1)), psi])
    sides = alternating_sides(num_steps, LEFT if yaw_per_step >= 0 else RIGHT)
    F, Y = footholds_from_frames(frames, sides, step_width, height_fn)
    return make_plan(F, sides, Y, limits=limits, **timing)


def stairs_walk(height_changes=FIG_5_12_HEIGHT_CHANGES, tread_length: float = 0.3,
                step_width: float = 0.2, foot_length: float = 0.22, limits=None, **timing):
    """One foothold per tread on stairs along +x; returns ``(plan, terrain)``.

    Tread ``j`` (1…n) is centred at ``x = j tread_length`` [m] at height
    ``Σ_{i≤j} height_changes[i-1]`` [m]; the initial feet stand at x = 0 on z = 0 and the final
    feet side by side on the last tread.  ``tread_length`` must exceed ``foot_length``.
    """
    from loco_drake.world.terrain import Terrain

    dh = as_finite_array("height_changes", height_changes, (None,))
    check_positive("tread_length", tread_length)
    check_positive("foot_length", foot_length)
    if tread_length <= foot_length:
        raise ConfigError(
            f"tread_length={tread_length!r} must exceed foot_length={foot_length!r}"
        )
    n = dh.size
    terrain = Terrain.steps((np.arange(1, n + 1) - 0.5) * tread_length,
                            np.concatenate([[0.0], np.cumsum(dh)]))
    x = np.concatenate([[0.0, 0.0], np.arange(1, n + 1) * tread_length, [n * tread_length]])
    frames = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    sides = alternating_sides(len(x), LEFT)
    F, Y = footholds_from_frames(frames, sides, step_width, terrain.height)
    return make_plan(F, sides, Y, limits=limits, **timing), terrain


VelocityCommand = Callable[[float], tuple]


def piecewise_constant_command(segments) -> VelocityCommand:
    """Command ``t ↦ (v_x, v_y, ω_z)`` from rows ``(t_start [s], v_x, v_y [m/s], ω_z [rad/s])``.

    Before the first ``t_start`` the command is zero.
    """
    seg = as_finite_array("segments", segments, (None, 4))
    if np.any(np.diff(seg[:, 0]) <= 0.0):
        raise ConfigError(f"segments start times {seg[:, 0].tolist()!r} must increase")

    def command(t: float) -> tuple:
        i = int(np.searchsorted(seg[:, 0], t, side="right")) - 1
        return (0.0, 0.0, 0.0) if i < 0 else tuple(seg[i, 1:].tolist())

    return command


def velocity_frames_step(frame, side: str, command, step_time: float) -> np.ndarray:
    """Next walking frame for a foothold on ``side`` under ``command = (v_x, v_y, ω_z)``.

    Forward motion ``v_x T`` every step; the lateral shift ``2 v_y T`` and the turn
    ``2 ω_z T`` only on steps of the foot on the side of the motion (it opens, the other
    closes), so the mean velocity is the command and the feet do not cross.
    """
    vx, vy, wz = (float(c) for c in command)
    leading = LEFT if vy > 0 else RIGHT
    turning = LEFT if wz > 0 else RIGHT
    dy = 2.0 * vy * step_time if side == leading else 0.0
    dpsi = 2.0 * wz * step_time if side == turning else 0.0
    mid = frame[2] + 0.5 * dpsi
    d = _rot(mid) @ np.array([vx * step_time, dy])
    return np.array([frame[0] + d[0], frame[1] + d[1], frame[2] + dpsi])


def extend_with_velocity(footholds, yaws, sides, command, times, step_time: float,
                         step_width: float, limits: FootstepLimits, height_fn=None):
    """Footholds ``len(footholds)…len(sides)-1`` from ``command(times[k])``, clamped per step.

    ``footholds``/``yaws`` are the fixed first ones (≥ 2); each new walking frame follows
    from the previous foothold's frame by :func:`velocity_frames_step`, and the last foothold
    is placed beside the one before it (the walk ends at rest).  Returns
    ``(footholds (K, 3), yaws (K,))`` with ``K = len(sides)``.
    """
    F = [np.asarray(f, dtype=float) for f in footholds]
    Y = [float(y) for y in yaws]
    K = len(sides)
    _check_callable("command", command)
    for k in range(len(F), K):
        frame = frame_of_foothold(F[k - 1], Y[k - 1], sides[k - 1], step_width)
        if k < K - 1:
            t = float(times[k])
            velocity = as_finite_array(f"command({t:g})", command(t), (3,))
            frame = velocity_frames_step(frame, sides[k], velocity, step_time)
        p, yaw = footholds_from_frames(frame[None], (sides[k],), step_width, height_fn)
        p = clamp_foothold(F[k - 1], Y[k - 1], p[0], sides[k], limits)
        if height_fn is not None:
            p[2] = float(height_fn(p[0], p[1]))
        F.append(p)
        Y.append(float(yaw[0]))
    return np.array(F), np.array(Y)


def velocity_walk(command: VelocityCommand, num_steps: int = 12, step_width: float = 0.2,
                  start=(0.0, 0.0, 0.0), first_side: str = LEFT, height_fn=None,
                  limits=None, step_time: float = 0.8, double_support_time: float = 0.2,
                  start_time: float = 0.0) -> FootstepPlan:
    """Footsteps from a walking-velocity command ``t ↦ (v_x, v_y, ω_z)`` [m/s, m/s, rad/s].

    The command is sampled at the lift-off of the swing that lands on each foothold
    (``t = t_{k-1} + T_ds``); each foothold is clamped to the reach of the previous one
    (:func:`clamp_foothold`).  ``start`` is the initial walking frame ``(x, y, ψ)``.
    """
    limits = FootstepLimits() if limits is None else limits
    _check_limits(limits)
    _check_callable("command", command)
    _check_count("num_steps", num_steps, 2)
    check_positive("step_time", step_time)
    check_nonnegative("double_support_time", double_support_time)
    _check_finite("start_time", start_time)
    sides = alternating_sides(num_steps, first_side)
    frame0 = as_finite_array("start", start, (3,))
    F0, Y0 = footholds_from_frames(np.array([frame0, frame0]), sides[:2], step_width, height_fn)
    times = start_time + (np.arange(num_steps) - 1) * step_time + double_support_time
    F, Y = extend_with_velocity(F0, Y0, sides, command, times, step_time, step_width, limits,
                                height_fn)
    return make_plan(F, sides, Y, step_time, double_support_time, start_time, limits)
