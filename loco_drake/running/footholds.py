"""Foot targets for BID running: from a velocity command, and without leg cross-over.

* :func:`footholds_from_command` — targets on the sway-free reference path of a joystick
  command (constant body-frame velocity and yaw rate), each shifted sideways by half the step
  width at the previewed instant of its touch-down (§6.8.2); the instants come from the
  vertical preview (``BidPlan.touchdown_times``), so the lateral offsets follow the preview.
* :func:`avoid_leg_crossover` — Fig. 6.7: move each intermediate target by the smallest
  distance so that the swing foot passes the stance foot on its own side.
"""

from __future__ import annotations

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array, check_nonnegative


def reference_pose(
    position: np.ndarray, heading: float, command: np.ndarray, times: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Reference path of a constant command ``[v_forward, v_left, yaw_rate]`` [m/s, rad/s].

    The body-frame velocity is rotated by ``θ(t) = θ0 + ω t`` and integrated in closed form.

    Args:
        position: reference position at t = 0 [m], (2,).
        heading: reference yaw θ0 at t = 0 [rad].
        command: ``[v_forward, v_left, yaw_rate]``, (3,).
        times: [s], (M,).

    Returns:
        (positions (M, 2) [m], headings (M,) [rad]).
    """
    v = np.asarray(command[:2], dtype=float)
    omega = float(command[2])
    t = np.asarray(times, dtype=float)
    theta = heading + omega * t
    if abs(omega) < 1e-9:
        c, s = np.cos(heading) * t, np.sin(heading) * t
    else:  # ∫ [cos θ, sin θ] dt
        c = (np.sin(theta) - np.sin(heading)) / omega
        s = (np.cos(heading) - np.cos(theta)) / omega
    # ∫ R(θ) v dt with R = [[cos, -sin], [sin, cos]]
    dx = c * v[0] - s * v[1]
    dy = s * v[0] + c * v[1]
    return np.asarray(position, dtype=float) + np.stack([dx, dy], axis=-1), theta


def footholds_from_command(
    position,
    heading: float,
    command,
    touchdown_times,
    step_width: float,
    first_side: int = 1,
) -> tuple[np.ndarray, np.ndarray]:
    """Foot targets for the previewed stances from a velocity/joystick command.

    Target i is the reference position at its touch-down instant plus ``side_i step_width/2``
    along the reference's left normal; sides alternate starting with ``first_side``
    (+1 left, -1 right).

    Args:
        position: reference position now [m], (2,).
        heading: reference yaw now [rad].
        command: ``[v_forward, v_left, yaw_rate]`` [m/s, m/s, rad/s], (3,).
        touchdown_times: time from now to each touch-down [s], (N,), e.g.
            ``plan.touchdown_times`` of the previous tick.
        step_width: lateral distance between left and right targets [m].
        first_side: +1 (left) or -1 (right) for the first target.

    Returns:
        (targets (N, 2) [m], sides (N,) of ±1).
    """
    pos = as_finite_array("position", position, (2,))
    cmd = as_finite_array("command", command, (3,))
    times = as_finite_array("touchdown_times", touchdown_times, (None,))
    width = check_nonnegative("step_width", step_width)
    if first_side not in (1, -1):
        raise ConfigError(f"first_side={first_side!r} must be +1 (left) or -1 (right)")
    ref, theta = reference_pose(pos, float(heading), cmd, times)
    sides = first_side * (1 - 2 * (np.arange(times.shape[0]) % 2))
    normal = np.stack([-np.sin(theta), np.cos(theta)], axis=-1)
    return ref + (0.5 * width * sides)[:, None] * normal, sides


def _signed_distance(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[float, np.ndarray]:
    """Signed distance of c from the directed line a → b (positive on its left), and the
    left unit normal; (0, 0) for a degenerate line."""
    d = b - a
    length = float(np.hypot(d[0], d[1]))
    if length < 1e-9:
        return 0.0, np.zeros(2)
    normal = np.array([-d[1], d[0]]) / length
    return float(normal @ (c - a)), normal


def avoid_leg_crossover(footholds, sides, clearance: float, sweeps: int = 3) -> np.ndarray:
    """Shift intermediate targets so that no swing leg crosses the stance leg (Fig. 6.7).

    While foot ``j+1`` swings from target ``j-1`` to target ``j+1``, the stance foot stands
    on target ``j``. A left stance foot must lie left of the swing line by at least
    ``clearance`` (a right one: right of it). Each violated target ``j`` (1 ≤ j ≤ N-2) is
    projected onto that half-plane, i.e. moved by the smallest Euclidean distance, along the
    line's normal; the first and last targets stay. ``sweeps`` passes settle the coupling of
    neighbouring corrections.

    Args:
        footholds: targets [m], (N, 2).
        sides: +1 for left, -1 for right feet, (N,).
        clearance: minimum distance of the stance foot from the swing line [m].
        sweeps: number of passes over the targets.

    Returns:
        Adjusted targets, (N, 2).
    """
    out = as_finite_array("footholds", footholds, (None, 2)).copy()
    side = np.asarray(sides)
    if side.shape != (out.shape[0],) or not np.all(np.abs(side) == 1):
        raise ConfigError(f"sides={sides!r} must hold ±1 for each of {out.shape[0]} footholds")
    gap = check_nonnegative("clearance", clearance)
    for _ in range(sweeps):
        moved = False
        for j in range(1, out.shape[0] - 1):
            dist, normal = _signed_distance(out[j - 1], out[j + 1], out[j])
            short = gap - side[j] * dist
            if short > 1e-12 and normal.any():
                out[j] += side[j] * short * normal
                moved = True
        if not moved:
            break
    return out


def leash_reference_offset(
    offset, com_xy, reference_xy, reference_velocity, heading: float, stance_time: float,
    limits, lean=None,
) -> np.ndarray:
    """Re-anchor a joystick reference to the measured CoM at a touch-down.

    The joystick targets put each foot on the reference at its touch-down instant (§6.8.2),
    so in the nominal gait the CoM touches down half a stance behind its foot: it is
    expected at ``r + o - v_ref T_s / 2`` (``r``, ``v_ref`` the reference position and
    velocity at the touch-down, ``o`` the current offset of the reference; the thesis'
    steady error of Fig. 6.15). A time-anchored reference keeps moving however far a push
    set the robot back, so its targets run away from the robot; here the deviation
    ``d = x_CoM - (r + o - v_ref T_s / 2)``, in the reference's heading frame, is held
    inside ``[-limits, limits]`` (along, across) by moving the reference by the excess:
    ``o' = o + R(θ) (d_h - clip(d_h))``. ``limits = (0, 0)`` integrates the reference from
    the measured CoM at every stance; infinite limits keep the time-anchored reference.
    Under a known push the gait leans into it: ``lean`` [m] (2,) is the expected shift of
    the CoM relative to its foot at touch-down, added to the expected position.

    Args:
        offset: current offset ``o`` of the reference [m], (2,).
        com_xy: measured horizontal CoM at the touch-down [m], (2,).
        reference_xy: reference position ``r`` at the touch-down [m], (2,).
        reference_velocity: reference velocity ``v_ref`` [m/s], (2,).
        heading: reference yaw θ [rad].
        stance_time: T_s [s].
        limits: half-widths (along, across the heading) of the allowed deviation [m], (2,).
        lean: expected CoM shift at touch-down under a push [m], (2,); None: zero.

    Returns:
        The new offset ``o'`` [m], (2,).
    """
    o = as_finite_array("offset", offset, (2,))
    x = as_finite_array("com_xy", com_xy, (2,))
    r = as_finite_array("reference_xy", reference_xy, (2,))
    v = as_finite_array("reference_velocity", reference_velocity, (2,))
    lim = np.asarray(limits, dtype=float)
    if lim.shape != (2,) or np.any(np.isnan(lim)) or np.any(lim < 0.0):
        raise ConfigError(f"limits={limits!r} must be two numbers >= 0 (along, across) [m]")
    check_nonnegative("stance_time", stance_time)
    d = x - (r + o - 0.5 * stance_time * v)
    if lean is not None:
        d = d - as_finite_array("lean", lean, (2,))
    c, s = np.cos(heading), np.sin(heading)
    d_h = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])
    excess = d_h - np.clip(d_h, -lim, lim)
    return o + np.array([c * excess[0] - s * excess[1], s * excess[0] + c * excess[1]])
