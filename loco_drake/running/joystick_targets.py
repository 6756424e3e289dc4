"""Foot targets for point-mass running: a virtual joystick or preplanned footholds (§6.8.1).

A target source tells the BID planner where stance ``j`` should be, given the previewed
touch-down instants. Both sources have the same two methods:

* ``footholds(first_index, touchdown_times, previous_foothold) -> (N, 3)`` targets [m] of
  stances ``first_index … first_index + N - 1`` (z: the floor height of each stance);
* ``side(index) -> ±1``: which foot (+1 left, -1 right) stands in stance ``index``.

:class:`JoystickReference` integrates a body-frame speed profile and a yaw-rate profile into
the sway-free nominal CoM path (``x_joystick`` of Fig. 6.10); :class:`JoystickTargets` puts
each target on that path at its previewed touch-down instant, half a step width to the side,
optionally moved by the leg cross-over avoidance of Fig. 6.7; :class:`PreplannedTargets` reads
a fixed list (stepping stones, Fig. 6.11).
"""

from __future__ import annotations

from math import cos, sin

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.running.footholds import avoid_leg_crossover
from loco_drake.tools.validation import as_finite_array, check_nonnegative, check_positive


class JoystickReference:
    """Nominal CoM path of a virtual joystick, integrated on a fine time grid.

    The forward speed [m/s] is piecewise linear through ``speed_points`` ``[(t, v), …]``
    (constant before the first and after the last point); the yaw rate [rad/s] is piecewise
    constant, ``yaw_rate_points`` ``[(t_start, ω), …]`` (0 before the first). Heading
    ``θ(t) = θ0 + ∫ω`` and position ``p(t) = p0 + ∫ v [cos θ, sin θ]`` are integrated with the
    trapezoidal rule on a ``resolution`` grid up to ``horizon`` [s] and extrapolated with
    the final speed and yaw rate beyond it.
    """

    def __init__(
        self,
        start_position=(0.0, 0.0),
        start_heading: float = 0.0,
        speed_points=((0.0, 1.0),),
        yaw_rate_points=(),
        horizon: float = 30.0,
        resolution: float = 1e-3,
    ) -> None:
        p0 = as_finite_array("start_position", start_position, (2,))
        speed = as_finite_array("speed_points", speed_points, (None, 2))
        if speed.shape[0] == 0 or np.any(np.diff(speed[:, 0]) < 0.0):
            raise ConfigError(f"speed_points={speed.tolist()!r} must be non-empty, in time order")
        yaw = as_finite_array("yaw_rate_points", np.reshape(yaw_rate_points, (-1, 2)), (None, 2))
        check_positive("horizon", horizon)
        check_positive("resolution", resolution)
        self._t = np.arange(0.0, horizon + resolution, resolution)
        self._speed = np.interp(self._t, speed[:, 0], speed[:, 1])
        self._rate = np.zeros_like(self._t)
        for t_start, rate in sorted(yaw.tolist()):
            self._rate[self._t >= t_start] = rate
        dt = np.diff(self._t)
        self._heading = float(start_heading) + np.concatenate(
            [[0.0], np.cumsum(0.5 * (self._rate[1:] + self._rate[:-1]) * dt)]
        )
        vel = self._speed[:, None] * np.stack([np.cos(self._heading), np.sin(self._heading)], 1)
        position = p0 + np.concatenate(
            [np.zeros((1, 2)), np.cumsum(0.5 * (vel[1:] + vel[:-1]) * dt[:, None], axis=0)]
        )
        # columns: x, y, vx, vy, heading — interpolated together on the uniform grid
        self._table = np.column_stack([position, vel, self._heading]).tolist()
        self._resolution = float(resolution)

    def pose(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Reference ``(position (M, 2) [m], velocity (M, 2) [m/s], heading (M,) [rad])``."""
        rows = [self.pose_row(float(ti)) for ti in np.atleast_1d(np.asarray(t, dtype=float))]
        out = np.array(rows).reshape(-1, 5)
        return out[:, :2], out[:, 2:4], out[:, 4]

    def _cell(self, t: float) -> tuple[int, float, float]:
        """``(i, w, beyond)``: the grid row ``i`` at or before ``t`` [s] (clamped to the
        table), the interpolation weight ``w`` towards row ``i + 1`` and the time [s] past
        the table's end (0 inside it)."""
        last = len(self._table) - 1
        u = min(max(t, 0.0), last * self._resolution) / self._resolution
        i = min(int(u), last - 1)
        return i, u - i, max(t - last * self._resolution, 0.0)

    def pose_row(self, t: float) -> list[float]:
        """``[x, y, vx, vy, heading]`` at one time ``t`` [s] (scalar fast path)."""
        i, w, beyond = self._cell(t)
        a, b = self._table[i], self._table[i + 1]
        x, y, vx, vy, th = (p + w * (q - p) for p, q in zip(a, b))
        if beyond > 0.0:  # straight-line extrapolation (enough for a preview)
            x, y, th = x + beyond * vx, y + beyond * vy, th + beyond * float(self._rate[-1])
        return [x, y, vx, vy, th]

    def heading_at(self, t: float) -> float:
        """The heading [rad] of :meth:`pose_row` at ``t`` [s] alone (for a caller sampling
        it every tick)."""
        i, w, beyond = self._cell(t)
        p, q = self._table[i][4], self._table[i + 1][4]
        th = p + w * (q - p)
        if beyond > 0.0:
            th = th + beyond * float(self._rate[-1])
        return th


class JoystickTargets:
    """Targets on the joystick path at their touch-down instants, ± half a step width.

    Args:
        reference: the :class:`JoystickReference`.
        step_width: lateral distance between left and right targets [m].
        first_side: foot of stance 0 (+1 left, -1 right).
        floor_height: height of the (flat) ground [m].
        crossover_clearance: if given, targets are moved so that every swing foot passes the
            stance foot on its own side by at least this distance [m] (Fig. 6.7); the
            previous executed foothold and one extra target beyond the preview anchor it.
    """

    def __init__(
        self,
        reference: JoystickReference,
        step_width: float = 0.2,
        first_side: int = 1,
        floor_height: float = 0.0,
        crossover_clearance: float | None = None,
    ) -> None:
        if first_side not in (1, -1):
            raise ConfigError(f"first_side={first_side!r} must be +1 (left) or -1 (right)")
        self.reference = reference
        self.step_width = check_nonnegative("step_width", step_width)
        self.first_side = first_side
        self.floor_height = float(floor_height)
        self.clearance = (
            None
            if crossover_clearance is None
            else check_nonnegative("crossover_clearance", crossover_clearance)
        )

    def side(self, index: int) -> int:
        """+1 if the left foot stands in stance ``index``, else -1."""
        return self.first_side if index % 2 == 0 else -self.first_side

    def footholds(self, first_index: int, touchdown_times, previous_foothold=None,
                  offset=None) -> np.ndarray:
        """Targets (N, 3) [m] of stances ``first_index …`` at absolute ``touchdown_times`` [s]
        on the reference shifted by ``offset`` [m] (2,) (its re-anchoring to the measured
        CoM, :func:`~loco_drake.running.leash_reference_offset`; None: not shifted)."""
        times = np.asarray(touchdown_times, dtype=float)
        n = times.size
        if self.clearance is not None:  # one more target anchors the last adjusted one
            times = np.append(times, 2.0 * times[-1] - times[-2])
        rows = [self.reference.pose_row(ti) for ti in times.tolist()]
        ox, oy = (0.0, 0.0) if offset is None else (float(offset[0]), float(offset[1]))
        half = 0.5 * self.step_width
        xy = np.array(
            [
                [
                    ox + r[0] - self.side(first_index + i) * half * sin(r[4]),
                    oy + r[1] + self.side(first_index + i) * half * cos(r[4]),
                ]
                for i, r in enumerate(rows)
            ]
        )
        sides = np.array([self.side(first_index + i) for i in range(times.size)])
        if self.clearance is not None and previous_foothold is not None:
            chain = np.vstack([np.asarray(previous_foothold, dtype=float)[:2], xy])
            chain_sides = np.concatenate([[-sides[0]], sides])
            xy = avoid_leg_crossover(chain, chain_sides, self.clearance)[1:]
        out = np.empty((n, 3))
        out[:, :2] = xy[:n]
        out[:, 2] = self.floor_height
        return out


class PreplannedTargets:
    """A fixed list of footholds (e.g. stepping-stone centres); beyond its end the last
    two-step stride is repeated.

    Args:
        footholds: targets (K, 3) [m], K ≥ 2; z is the floor height of each stance.
        first_side: foot of stance 0 (+1 left, -1 right).
    """

    def __init__(self, footholds, first_side: int = 1) -> None:
        self.targets = as_finite_array("footholds", footholds, (None, 3))
        if self.targets.shape[0] < 3:
            raise ConfigError(f"footholds has {self.targets.shape[0]} rows; need at least 3")
        if first_side not in (1, -1):
            raise ConfigError(f"first_side={first_side!r} must be +1 (left) or -1 (right)")
        self.first_side = first_side

    def side(self, index: int) -> int:
        """+1 if the left foot stands in stance ``index``, else -1."""
        return self.first_side if index % 2 == 0 else -self.first_side

    def target(self, index: int) -> np.ndarray:
        """Target of stance ``index`` [m], (3,)."""
        k = self.targets.shape[0]
        if index < k:
            return self.targets[index]
        periods, rest = divmod(index - (k - 2), 2)
        stride = self.targets[-1] - self.targets[-3]
        stride[2] = 0.0
        return self.targets[k - 2 + rest] + periods * stride

    def footholds(self, first_index: int, touchdown_times, previous_foothold=None) -> np.ndarray:
        """Targets (N, 3) [m] of stances ``first_index …`` (the times are not needed)."""
        n = np.asarray(touchdown_times).size
        return np.array([self.target(first_index + i) for i in range(n)])
