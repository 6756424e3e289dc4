"""Closed-form DCM reference trajectories over smooth eCMP transitions (5.34)–(5.45).

A plan is a sequence of ``N`` eCMP waypoints ``r_0 … r_{N-1}`` [m] joined by ``N - 1``
transitions of durations ``T_i`` [s].  Over transition ``i`` the eCMP follows the quintic
blend (5.34)

    ``r_ecmp(t) = r_i + φ(t/T_i) (r_{i+1} - r_i)``,  ``φ(τ) = 10τ³ - 15τ⁴ + 6τ⁵``,

so eCMP and VRP (``r_vrp = r_ecmp + Δz_vrp ẑ``, (5.38)) are C² at the waypoints.  A
transition with ``r_i = r_{i+1}`` is a constant-eCMP phase.  The DCM solves
``ξ̇ = (ξ - r_vrp)/b`` (5.39) with ``b = sqrt(Δz_vrp/g)``; over transition ``i`` (5.40)

    ``ξ(t) = v_i + e^{(t-T)/b} (ξ_end,i - v_i) + s(t) Δv``,
    ``s(t) = Σ_{k=0..5} b^k [φ^(k)(t) - e^{(t-T)/b} φ^(k)(T)]``  (5.41),

with ``v_i`` the VRP waypoint and ``Δv = v_{i+1} - v_i``.  The terminal constraint is
``ξ_end,N-2 = v_{N-1}`` and the backward iteration (5.42)–(5.43) gives every ``ξ_ini,i``.
Writing ``E_i = e^{-T_i/b}`` and ``σ_i = s_i(0)``, it is the linear recurrence

    ``ξ_ini,i = (1 - E_i - σ_i) v_i + σ_i v_{i+1} + E_i ξ_ini,i+1``,

evaluated here over plain floats (it is short and sequential).  The DCM velocity is
(5.45) ``ξ̇ = (ξ - r_vrp)/b``.

Numerics: for short transitions (``β = b/T`` large) the terms of (5.41) are of order
``720 β⁵`` and cancel.  For ``β > 2`` the same function is evaluated from the equivalent
series ``s = -[e^{-x} - 1 + Σ_{m=3,4,5} c_m β^m R_m(x)]``, ``x = (T - t)/b``,
``R_m(x) = e^{-x} - Σ_{j≤m} (-x)^j/j!``, ``c = (60, 360, 720)``, whose terms are
all well scaled.  Both forms agree to ~1e-14 at the switch.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from itertools import accumulate

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import (
    as_finite_array,
    check_nonnegative,
    check_positive,
    short_repr,
)

#: Above this ``β = b/T`` the series form of ``s(t)`` is used (see module docstring).
SERIES_BETA = 2.0
_N_SERIES = 14


def _series_coefficients() -> tuple[tuple[float, ...], ...]:
    """Coefficients of ``σ(x)`` (x = T/b) and of ``Q_m(x) = Σ_{j>m} (-1)^j x^{j-m}/j!``."""
    f = math.factorial
    sigma = tuple(
        -((-1) ** n) * (1 / f(n) - 60 / f(n + 3) + 360 / f(n + 4) - 720 / f(n + 5))
        for n in range(1, _N_SERIES + 1)
    )
    q = tuple(tuple((-1) ** j / f(j) for j in range(m + 1, m + 1 + _N_SERIES)) for m in (3, 4, 5))
    return (sigma, *q)


_SIGMA_COEFFS, _Q3, _Q4, _Q5 = (c[::-1] for c in _series_coefficients())


def _horner(coeffs_high_first, x: float) -> float:
    acc = 0.0
    for c in coeffs_high_first:
        acc = acc * x + c
    return acc


def _coefficients(x: float) -> tuple[float, float]:
    """``(E, σ) = (e^{-x}, s(0))`` of (5.42) for ``x = T/b`` (dimensionless)."""
    E = math.exp(-x)
    if x * SERIES_BETA < 1.0:
        return E, _horner(_SIGMA_COEFFS, x) * x
    beta = 1.0 / x
    b3 = beta * beta * beta
    sigma = b3 * (60.0 + beta * (-360.0 + 720.0 * beta)) - E * (
        1.0 + b3 * (60.0 + beta * (360.0 + 720.0 * beta))
    )
    return E, sigma


#: ``x = T/b`` → ``(E, σ)``; durations repeat from one replanning to the next.
_COEFF_CACHE: dict[float, tuple[float, float]] = {}
_COEFF_CACHE_SIZE = 4096


def _s_series(tl: float, T: float, b: float, tau: float) -> float:
    """``s(t)`` of (5.41) from its series form, for short transitions (``b/T > 2``)."""
    x = (T - tl) / b
    y = 1.0 - tau
    q = 60.0 * _horner(_Q3, x) + y * (360.0 * _horner(_Q4, x) + 720.0 * y * _horner(_Q5, x))
    return -(math.expm1(-x) + y * y * y * x * q)


def _s_closed(beta: float, tau: float, phi: float, ex: float) -> float:
    """``s(t)`` of (5.41) in closed form (accurate for ``β = b/T ≤ 2``).

    ``tau = t/T``, ``phi = φ(tau)``, ``ex = e^{(t-T)/b}``; the ``φ^(k)`` are the
    τ-derivatives of ``φ`` scaled by ``T^-k``, hence the powers of ``β``.
    """
    u = 1.0 - tau
    d1 = 30.0 * tau * tau * u * u
    d2 = 60.0 * tau * u * (1.0 - 2.0 * tau)
    d3 = 60.0 + tau * (-360.0 + 360.0 * tau)
    d4 = -360.0 + 720.0 * tau
    particular = phi + beta * (d1 + beta * (d2 + beta * (d3 + beta * (d4 + beta * 720.0))))
    b3 = beta * beta * beta
    return particular - ex * (1.0 + b3 * (60.0 + beta * (360.0 + 720.0 * beta)))


def shape_function(tl: float, T: float, b: float) -> float:
    """``s(t)`` of (5.41) at local time ``tl`` ∈ [0, T] [s] of a transition of duration T."""
    tau = tl / T
    if b / T > SERIES_BETA:
        return _s_series(tl, T, b, tau)
    phi = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
    return _s_closed(b / T, tau, phi, math.exp((tl - T) / b))


def _time(t) -> float:
    """``t`` [s] as a float; :class:`ConfigError` for NaN or a non-number (±inf clamp)."""
    try:
        t = float(t)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"t={short_repr(t)} is not a time") from exc
    if math.isnan(t):
        raise ConfigError("t=nan is not a time")
    return t


class DcmPlan:
    """A DCM reference over eCMP transitions, built by :func:`plan_dcm` or :class:`DcmPlanner`.

    Attributes:
        b: DCM time constant ``sqrt(dz_vrp/g)`` [s].
        dz_vrp: VRP height above the eCMP [m].
        g: gravity [m/s²].
        ecmp_waypoints: (N, 3) eCMP waypoints [m].
        durations: (N-1,) transition durations [s].
        times: (N,) start time of each transition, ``times[0] = 0``, ``times[-1] = duration``.
        duration: total duration [s].
        xi_ini, xi_end: (N-1, 3) DCM at the start/end of each transition [m].

    Times are measured from the start of the plan.  Queries outside ``[0, duration]`` are
    clamped to the nearest end (before 0: the initial state; after the end: the terminal
    state, where ``ξ = r_vrp`` of the last waypoint and ``ξ̇ = 0``).
    """

    __slots__ = (
        "_T",
        "_c",
        "_cache",
        "_t",
        "_v",
        "_w",
        "_xi_end",
        "_xi_ini",
        "b",
        "dz_vrp",
        "g",
    )

    def __init__(self, b, dz_vrp, g, waypoints, vrp_list, durations, times, xi_ini, xi_end, coeffs):
        self.b = b
        self.dz_vrp = dz_vrp
        self.g = g
        self._w = waypoints  # (N, 3) ndarray
        self._v = vrp_list  # N lists [x, y, z + dz]
        self._T = durations  # list of N-1 floats
        self._t = times  # list of N floats
        self._xi_ini = xi_ini  # list of N-1 tuples
        self._xi_end = xi_end
        self._c = coeffs  # list of N-1 (E_i, σ_i)
        self._cache = {}

    # -- array views (built on first access) ---------------------------------------------
    def _array(self, key, make):
        arr = self._cache.get(key)
        if arr is None:
            arr = np.array(make(), dtype=float)
            arr.flags.writeable = False
            self._cache[key] = arr
        return arr

    @property
    def ecmp_waypoints(self) -> np.ndarray:
        return self._w

    @property
    def durations(self) -> np.ndarray:
        return self._array("T", lambda: self._T)

    @property
    def times(self) -> np.ndarray:
        return self._array("t", lambda: self._t)

    @property
    def duration(self) -> float:
        return self._t[-1]

    @property
    def num_transitions(self) -> int:
        return len(self._T)

    @property
    def xi_ini(self) -> np.ndarray:
        return self._array("xi_ini", lambda: self._xi_ini)

    @property
    def xi_end(self) -> np.ndarray:
        return self._array("xi_end", lambda: self._xi_end)

    @property
    def vrp_waypoints(self) -> np.ndarray:
        """(N, 3) VRP waypoints ``r_ecmp + dz_vrp ẑ`` [m] (5.38)."""
        return self._array("v", lambda: self._v)

    # -- queries -----------------------------------------------------------------------------
    def transition_index(self, t: float) -> int:
        """Index of the transition active at ``t`` [s] (clamped; a boundary starts the next)."""
        i = bisect_right(self._t, _time(t)) - 1
        n = len(self._T) - 1
        return max(min(i, n), 0)

    def _local(self, t: float):
        t = _time(t)
        i = self.transition_index(t)
        T = self._T[i]
        tl = t - self._t[i]
        tl = max(min(tl, T), 0.0)
        return i, T, tl, tl / T

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """DCM ``ξ`` [m], DCM velocity ``ξ̇`` [m/s] and VRP ``r_vrp`` [m] at ``t`` [s].

        (5.40), (5.45), (5.38); ``t`` is clamped to ``[0, duration]``.  The three arrays are
        rows of one freshly allocated (3, 3) array.
        """
        out = np.array(self.sample_floats(t))
        return out[0], out[1], out[2]

    def sample_floats(self, t: float) -> tuple[tuple, tuple, tuple]:
        """:meth:`sample` as three tuples of floats (for callers on plain floats)."""
        t = _time(t)
        ts = self._t
        i = bisect_right(ts, t) - 1
        n = len(ts) - 2
        i = max(min(i, n), 0)
        T = self._T[i]
        tl = t - ts[i]
        tl = max(min(tl, T), 0.0)
        tau = tl / T
        b = self.b
        phi = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
        ex = math.exp((tl - T) / b)
        beta = b / T
        if beta > SERIES_BETA:
            s = _s_series(tl, T, b, tau)
        else:
            s = _s_closed(beta, tau, phi, ex)
        v0, v1, v2 = self._v[i]
        w0, w1, w2 = self._v[i + 1]
        e0, e1, e2 = self._xi_end[i]
        d0, d1, d2 = w0 - v0, w1 - v1, w2 - v2
        x0 = v0 + ex * (e0 - v0) + s * d0
        x1 = v1 + ex * (e1 - v1) + s * d1
        x2 = v2 + ex * (e2 - v2) + s * d2
        r0, r1, r2 = v0 + phi * d0, v1 + phi * d1, v2 + phi * d2
        return (x0, x1, x2), ((x0 - r0) / b, (x1 - r1) / b, (x2 - r2) / b), (r0, r1, r2)

    def dcm(self, t: float) -> np.ndarray:
        """DCM ``ξ(t)`` [m] (5.40)."""
        return self.sample(t)[0]

    def vrp(self, t: float) -> np.ndarray:
        """VRP ``r_vrp(t)`` [m] (5.38)."""
        i, _T, _tl, tau = self._local(t)
        phi = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
        v, w = self._v[i], self._v[i + 1]
        return np.array([v[k] + phi * (w[k] - v[k]) for k in range(3)])

    def ecmp(self, t: float) -> np.ndarray:
        """eCMP ``r_ecmp(t)`` [m] (5.34)."""
        r = self.vrp(t)
        r[2] -= self.dz_vrp
        return r

    def ecmp_rate(self, t: float) -> np.ndarray:
        """eCMP velocity [m/s] (5.35); zero at waypoints and while clamped."""
        i, T, _tl, tau = self._local(t)
        dphi = 30.0 * tau * tau * (1.0 - tau) ** 2 / T
        return dphi * (self._w[i + 1] - self._w[i])

    def ecmp_acceleration(self, t: float) -> np.ndarray:
        """eCMP acceleration [m/s²] (5.36); zero at waypoints."""
        i, T, _tl, tau = self._local(t)
        ddphi = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (T * T)
        return ddphi * (self._w[i + 1] - self._w[i])

    def sample_many(self, ts) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Vectorised :meth:`sample`: ``ts`` (M,) [s] → ``ξ``, ``ξ̇``, ``r_vrp`` each (M, 3)."""
        try:
            ts = np.asarray(ts, dtype=float).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"ts={short_repr(ts)} is not an array of times") from exc
        if np.isnan(ts).any():
            raise ConfigError(f"ts={short_repr(ts)} contains NaN")
        t_arr = np.asarray(self._t)
        T_arr = np.asarray(self._T)
        n = len(self._T)
        idx = np.clip(np.searchsorted(t_arr, ts, side="right") - 1, 0, n - 1)
        T = T_arr[idx]
        tl = np.clip(ts - t_arr[idx], 0.0, T)
        tau = tl / T
        b = self.b
        phi = tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))
        ex = np.exp((tl - T) / b)
        beta = b / T
        with np.errstate(over="ignore", invalid="ignore"):
            s = _s_closed(beta, tau, phi, ex)
        short = beta > SERIES_BETA
        if np.any(short):
            x, y = (T[short] - tl[short]) / b, 1.0 - tau[short]
            q = 60.0 * _horner(_Q3, x) + y * (360.0 * _horner(_Q4, x) + 720.0 * y * _horner(_Q5, x))
            s[short] = -(np.expm1(-x) + y**3 * x * q)
        V = np.asarray(self._v)
        v, d = V[idx], V[idx + 1] - V[idx]
        xi = v + ex[:, None] * (np.asarray(self._xi_end)[idx] - v) + s[:, None] * d
        vrp = v + phi[:, None] * d
        return xi, (xi - vrp) / b, vrp

    def __repr__(self) -> str:
        return (
            f"DcmPlan(transitions={len(self._T)}, duration={self.duration:.3f} s, b={self.b:.4f} s)"
        )


class DcmPlanner:
    """Replans :class:`DcmPlan` s quickly for a fixed ``dz_vrp`` [m] and ``g`` [m/s²].

    ``plan(..., validate=False)`` skips the input checks (for callers that validated
    once, e.g. a system whose waypoints come from a checked footstep plan); bad input then
    gives undefined results.  With ``validate=True`` the checks cost little: shapes and
    signs are tested up front and finiteness on the result; only a failure runs the
    detailed checks that name the offending field.
    """

    __slots__ = ("b", "dz_vrp", "g")

    def __init__(self, dz_vrp: float, g: float = 9.81):
        self.dz_vrp = check_positive("dz_vrp", dz_vrp)
        self.g = check_positive("g", g)
        self.b = math.sqrt(self.dz_vrp / self.g)

    def plan(self, ecmp_waypoints, durations, validate: bool = True) -> DcmPlan:
        """Plan over ``ecmp_waypoints`` (N, 3) [m] and ``durations`` (N-1,) [s] (5.42)."""
        return _plan_checked(ecmp_waypoints, durations, self.dz_vrp, self.g, self.b, validate)

    def replan(self, base: DcmPlan, start: int, rows) -> DcmPlan:
        """``base`` with its eCMP waypoints ``start …`` replaced by ``rows`` (M, 3) [m].

        The same plan as :meth:`plan` over the new waypoints, number for number: the
        backward iteration (5.42)–(5.43) is resumed from ``base`` after the last replaced
        waypoint (its later transitions see the same numbers), so only the transitions up
        to it are recomputed.  For step adjustment, which moves one foothold every tick.
        ``base`` must come from this planner; inputs are not checked.
        """
        return _replan(base, start, np.asarray(rows, dtype=float))


def plan_dcm(ecmp_waypoints, durations, dz_vrp, g=9.81, *, validate: bool = True) -> DcmPlan:
    """DCM reference over eCMP waypoints by closed-form backward iteration (5.34)–(5.45).

    Args:
        ecmp_waypoints: (N, 3) eCMP waypoints [m], N ≥ 2.
        durations: (N-1,) duration of each transition [s], each > 0.
        dz_vrp: VRP height above the eCMP [m], > 0 (5.28).
        g: gravity [m/s²], > 0.
        validate: check the inputs (raise :class:`ConfigError` naming field and value);
            with ``False`` bad input gives undefined results.

    Returns:
        The :class:`DcmPlan`, with terminal constraint ``ξ_end,N-2 = r_vrp`` of the last
        waypoint.
    """
    if validate:
        if not (type(dz_vrp) is float and 0.0 < dz_vrp < math.inf):
            dz_vrp = check_positive("dz_vrp", dz_vrp)
        if not (type(g) is float and 0.0 < g < math.inf):
            g = check_positive("g", g)
    dz_vrp, g = float(dz_vrp), float(g)
    return _plan_checked(ecmp_waypoints, durations, dz_vrp, g, math.sqrt(dz_vrp / g), validate)


def _plan_checked(ecmp_waypoints, durations, dz, g, b, validate) -> DcmPlan:
    try:
        W = np.array(ecmp_waypoints, dtype=float)
        T = durations.tolist() if isinstance(durations, np.ndarray) else list(durations)
        ok = not validate or (
            W.ndim == 2
            and W.shape[1] == 3
            and W.shape[0] >= 2
            and len(T) == W.shape[0] - 1
            and min(T) > 0.0
        )
    except (TypeError, ValueError):
        ok = False
    if not ok:
        _validate(ecmp_waypoints, durations)  # raises, naming the field
        raise ConfigError(f"durations={durations!r} is not a sequence of numbers")
    plan = _plan(W, T, dz, g, b)
    if validate and not (math.isfinite(sum(plan._xi_ini[0])) and math.isfinite(plan._t[-1])):
        _validate(ecmp_waypoints, durations)
        raise ConfigError("the DCM plan overflowed: waypoints or durations too large")
    return plan


def _validate(ecmp_waypoints, durations):
    """Detailed checks; raise :class:`ConfigError` naming the field and value."""
    W = as_finite_array("ecmp_waypoints", ecmp_waypoints, (None, 3))
    if W.shape[0] < 2:
        raise ConfigError(f"ecmp_waypoints has {W.shape[0]} rows; a plan needs at least 2")
    T = as_finite_array("durations", durations, (W.shape[0] - 1,))
    bad = np.flatnonzero(~(T > 0.0))
    if bad.size:
        i = int(bad[0])
        raise ConfigError(f"durations[{i}]={T[i]!r} must be > 0")
    return W, T


def _plan(W: np.ndarray, T: list, dz: float, g: float, b: float) -> DcmPlan:
    """Backward iteration (5.42)–(5.43) over floats; see the module docstring."""
    n = len(T)
    W.flags.writeable = False
    v = W.tolist()
    for p in v:
        p[2] += dz
    xi_ini = [None] * n
    coeffs = [None] * n
    X, Y, Z = v[n]
    cache = _COEFF_CACHE
    if len(cache) > _COEFF_CACHE_SIZE:
        cache.clear()
    for i in range(n - 1, -1, -1):
        x = T[i] / b
        c = cache.get(x)
        if c is None:
            c = cache[x] = _coefficients(x)
        coeffs[i] = c
        E, s = c
        p = v[i]
        q = v[i + 1]
        a = 1.0 - E - s
        X = a * p[0] + s * q[0] + E * X
        Y = a * p[1] + s * q[1] + E * Y
        Z = a * p[2] + s * q[2] + E * Z
        xi_ini[i] = (X, Y, Z)
    xi_end = xi_ini[1:]
    xi_end.append(tuple(v[n]))
    times = [0.0, *accumulate(T)]
    return DcmPlan(b, dz, g, W, v, T, times, xi_ini, xi_end, coeffs)


def _replan(base: DcmPlan, start: int, rows: np.ndarray) -> DcmPlan:
    """:meth:`DcmPlanner.replan`; the loop is :func:`_plan`'s, resumed."""
    W = base._w.copy()
    stop = start + rows.shape[0]  # one past the last replaced waypoint
    W[start:stop] = rows
    W.flags.writeable = False
    dz, T = base.dz_vrp, base._T
    n = len(T)
    v = list(base._v)
    for j, p in enumerate(rows.tolist(), start):
        p[2] += dz
        v[j] = p
    xi_ini = list(base._xi_ini)
    coeffs = base._c  # same durations
    X, Y, Z = v[n] if stop > n else (xi_ini[stop] if stop < n else base._xi_end[n - 1])
    for i in range(min(stop, n) - 1, -1, -1):
        E, s = coeffs[i]
        p = v[i]
        q = v[i + 1]
        a = 1.0 - E - s
        X = a * p[0] + s * q[0] + E * X
        Y = a * p[1] + s * q[1] + E * Y
        Z = a * p[2] + s * q[2] + E * Z
        xi_ini[i] = (X, Y, Z)
    xi_end = xi_ini[1:]
    xi_end.append(tuple(v[n]))
    return DcmPlan(base.b, dz, base.g, W, v, T, base._t, xi_ini, xi_end, coeffs)


def step_adjustment_gains(plan: DcmPlan, adjustable) -> np.ndarray:
    """Sensitivities ``α_i = ∂ξ_ini,i/∂Δr`` of the initial DCMs to a common waypoint shift.

    Every waypoint ``k`` with ``adjustable[k]`` is moved by the same offset ``Δr`` [m]
    (5.64).  Because the plan is linear in the waypoints, ``ξ_ini,i`` moves by ``α_i Δr``
    with the backward recursion (5.65), started from the terminal constraint
    ``α_end = v_{N-1}``:

        ``α_i = v_i + E_i (α_{i+1} - v_i) + σ_i (v_{i+1} - v_i)``,

    ``v_k ∈ {0, 1}`` the adjustable mask, ``E_i = e^{-T_i/b}``, ``σ_i = s_i(0)``.

    Args:
        plan: the nominal plan.
        adjustable: (N,) bool mask of the shifted eCMP waypoints.

    Returns:
        (N-1,) gains ``α_i`` (the same for all three axes) [-].
    """
    if not isinstance(plan, DcmPlan):
        raise ConfigError(f"plan={short_repr(plan)} must be a DcmPlan")
    mask = np.asarray(adjustable)
    N = plan.ecmp_waypoints.shape[0]
    if mask.shape != (N,) or mask.dtype != bool:
        raise ConfigError(
            f"adjustable must be a bool array of shape ({N},), got {mask.dtype} {mask.shape}"
        )
    m = mask.astype(float).tolist()
    alpha = np.empty(N - 1)
    a = m[-1]
    for i in range(N - 2, -1, -1):
        E, s = plan._c[i]
        a = m[i] + E * (a - m[i]) + s * (m[i + 1] - m[i])
        alpha[i] = a
    return alpha


def first_affected_transition(adjustable) -> int:
    """Index of the first transition whose eCMP moves when the adjustable waypoints move.

    That is the first transition ending on (or starting from) an adjustable waypoint.
    """
    raw = np.asarray(adjustable)
    if raw.ndim != 1 or raw.dtype.kind not in "biuf":
        raise ConfigError(f"adjustable={short_repr(adjustable)} must be a 1-D bool mask")
    hits = np.flatnonzero(raw.astype(bool))
    if hits.size == 0:
        raise ConfigError("adjustable has no True entry: no waypoint can be adjusted")
    return max(int(hits[0]) - 1, 0)


def step_adjustment_offset(dcm_error, alpha_first_affected: float, min_alpha: float = 1e-6):
    """Common waypoint offset ``Δr = Δξ / α_FA`` [m] that cancels the DCM error (5.67).

    Args:
        dcm_error: (3,) current DCM error ``ξ - ξ_ref`` [m], assumed to persist until the
            first affected transition begins.
        alpha_first_affected: gain ``α_FA`` of that transition (:func:`step_adjustment_gains`).
        min_alpha: smallest accepted ``|α_FA|``; a smaller gain would ask for a huge shift.

    Raises:
        InfeasibleError: ``|alpha_first_affected| < min_alpha``.
    """
    from loco_drake.errors import InfeasibleError

    err = as_finite_array("dcm_error", dcm_error, (3,))
    min_alpha = check_nonnegative("min_alpha", min_alpha)
    try:
        a = float(alpha_first_affected)
    except (TypeError, ValueError) as exc:
        raise ConfigError(
            f"alpha_first_affected={short_repr(alpha_first_affected)} is not a number"
        ) from exc
    if not math.isfinite(a) or abs(a) < min_alpha:
        raise InfeasibleError(
            f"alpha_first_affected={alpha_first_affected!r} is too small (|alpha| < "
            f"{min_alpha}): the adjustable waypoints barely move this DCM"
        )
    return err / a
