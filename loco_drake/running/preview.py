"""Preview of the upcoming stance and flight phases, per stance in scalar arithmetic.

The planner calls these every tick for a handful of stances, so they work on Python floats
(fixed-size closed forms, no array overhead). The same mathematics in vectorised form lives in
:mod:`loco_drake.running.stance_profiles` and :mod:`loco_drake.running.focusing`; the tests
check that both agree.

* :func:`vertical_stance` solves (6.9)–(6.17) for one stance.
* :func:`horizontal_stance_maps` returns the affine maps (6.37)–(6.39) of one stance, from
  touch-down state ``(x0, v0)`` and foot position ``f`` to the best-focused parameters and to
  the take-off state, identical for x and y:
  ``[p4, p5] = coef_position x0 + coef_velocity v0 + coef_foot f`` and
  ``[x_TO, ẋ_TO] = state_map [x0, v0] + foot_map f``.
* :func:`preview_stances` chains the vertical profiles: each take-off meets its apex exactly,
  so the next touch-down velocity is ``-sqrt(2g (Δz_apex - Δz_TD))`` and only the first
  touch-down state depends on the measured state.

Known perturbation force (an extension of (6.3)–(6.39)). With a constant force ``F_p`` on
the CoM besides gravity and the leg force ``F_leg`` (the contact force, F_ext of (6.45)),
``m ẍ = F_leg + m g_vec + F_p``; write ``e = F_p/m`` [m/s²]. The flights are ballistic in the field ``g_vec + e``, so (6.3)–(6.8)
hold with ``g' = g - e_z`` for g and the horizontal motion gains ``e_xy t²/2``. In stance the
boundary conditions "no leg force at touch-down and take-off" become ``z̈(0) = z̈(T_s) = -g'``
and ``ẍ(0) = ẍ(T_s) = e_x``: the vertical profile (6.9)–(6.17) is the one of the field g', and
the horizontal one (6.18) gains ``p2 = e_x/2``,
``x(t) = x_TD + ẋ_TD t + (e_x/2) t² + p4 φ4(t) + p5 φ5(t)``. The leg force line
``(ẍ - e_x, z̈ + g')`` then meets the floor at ``x_int = x_TD + ẋ_TD t + (e_x/2) t² + p4 ψ4 +
p5 ψ5`` (6.21)–(6.26) with ``w`` of the field g': the basis of the focusing (6.27)–(6.36)
gains ``t²``, whose mean ``T_s²/3`` and covariances with ``ψ4, ψ5`` add a term in ``e_x``
to the focused parameters and to the foot position. The fifth condition (6.19) keeps its
direction ``(c4, c5)`` (only its right side moves by ``-e_x (T_s + T_f)²/2``, and the
foot condition eliminates it), so every map of (6.37)–(6.39) gains one column in ``e_x``:
``[p4, p5] += coef_accel e_x`` and ``[x_TO, ẋ_TO] += accel_map e_x``, identical for y. The
leg then supplies ``m (ẍ - e) - m g_vec``; ``e = 0`` gives the thesis' equations exactly.
"""

from __future__ import annotations

from math import sqrt
from typing import NamedTuple

from loco_drake.errors import InfeasibleError
from loco_drake.running.flight import GRAVITY

_G = GRAVITY


def vertical_stance(
    z_td: float,
    zd_td: float,
    stance_time: float,
    z_apex: float | None,
    index: int = 0,
    gravity: float = _G,
    flight_gravity: float | None = None,
) -> tuple[float, float, float]:
    """Vertical free parameter ``a``, take-off velocity ``u`` and height z_TO, (6.9)–(6.17).

    ``z_apex=None`` is the terminal full stop ``ż_TO = 0``. See
    :func:`loco_drake.running.stance_profiles.vertical_takeoff_velocity`. ``gravity`` is the
    effective ``g' = g - e_z`` [m/s²] under a known vertical perturbation force (module
    docstring); the profile is then ``z_TD + ż_TD t - g' t²/2 + a (t⁴ - 2 T_s t³)``. The
    apex is met in the field ``flight_gravity`` (None: the same g'); ``z_TO = z_TD + (ż_TD +
    ż_TO) T_s/2`` holds for any g'.
    """
    g = gravity if flight_gravity is None else flight_gravity
    T = stance_time
    if z_apex is None:
        u = 0.0
    else:
        offset = z_td + 0.5 * zd_td * T - z_apex
        if offset >= 0.0:
            raise InfeasibleError(
                f"apex height {z_apex!r} m after stance {index} is not reachable with an upward "
                f"take-off from touch-down height {z_td!r} m"
            )
        gt = g * T
        u = 0.5 * (-gt + sqrt(gt * gt - 8.0 * g * offset))
    a = (zd_td - gravity * T - u) / (2.0 * T * T * T)
    return a, u, z_td + 0.5 * (zd_td + u) * T


class StanceMaps(NamedTuple):
    """Affine maps of one stance (see module docstring); tuples of floats.

    ``coef_accel`` and ``accel_map`` are the columns of the perturbation acceleration ``e``
    of the same axis (zero effect for ``e = 0``).
    """

    coef_position: tuple[float, float]
    coef_velocity: tuple[float, float]
    coef_foot: tuple[float, float]
    state_map: tuple[float, float, float, float]  # row-major 2x2
    foot_map: tuple[float, float]
    coef_accel: tuple[float, float] = (0.0, 0.0)
    accel_map: tuple[float, float] = (0.0, 0.0)


def _centred_moments(T: float, w0: float, w1: float, w2: float) -> tuple:
    """Exact mean and centred Gram entries of the basis ``[t, ψ4, ψ5]`` over ``[0, T]``.

    Closed forms of ``m_j = (1/T)∫ b_j`` and ``G_jk = (1/T)∫ (b_j - m_j)(b_k - m_k)`` for
    ``w(t) = w0 + w1 t + w2 t² - 2 T t³ + t⁴``, ``ψ4 = -(w0 + w1 t + w2 t²)`` and
    ``ψ5 = t⁵ - (10/3) T² t³ - (5/3)(t + T) w`` ((6.27)–(6.34) in reduced variables). The
    vectorised :func:`loco_drake.running.focusing.intersection_moments` computes the same
    quantities from the polynomial coefficients.
    """
    T2 = T * T
    T4 = T2 * T2
    m4 = -(2.0 * T2 * w2 + 3.0 * T * w1 + 6.0 * w0) / 6.0
    m5 = -T * (-8.0 * T4 + 35.0 * T2 * w2 + 50.0 * T * w1 + 90.0 * w0) / 36.0
    g01 = -T2 * (T * w2 + w1) / 12.0
    g02 = -T2 * (-36.0 * T4 + 133.0 * T2 * w2 + 140.0 * T * w1 + 70.0 * w0) / 504.0
    g11 = T2 * (16.0 * T2 * w2 * w2 + 30.0 * T * w1 * w2 + 15.0 * w1 * w1) / 180.0
    g12 = (
        T2
        * (
            T
            * (
                -122.0 * T4 * w2
                - 108.0 * T2 * T * w1
                + 434.0 * T2 * w2 * w2
                + 833.0 * T * w1 * w2
                + 210.0 * w0 * w2
                + 420.0 * w1 * w1
            )
            + 210.0 * w0 * w1
        )
        / 1512.0
    )
    g22 = (
        T2
        * (
            7728.0 * T4 * T4
            - 53020.0 * T4 * T2 * w2
            - 50600.0 * T4 * T * w1
            - 23760.0 * T4 * w0
            + 93115.0 * T4 * w2 * w2
            + 183260.0 * T2 * T * w1 * w2
            + 87780.0 * T2 * w0 * w2
            + 93940.0 * T2 * w1 * w1
            + 92400.0 * T * w0 * w1
            + 23100.0 * w0 * w0
        )
        / 99792.0
    )
    return m4, m5, g01, g02, g11, g12, g22


def _square_covariances(T: float, w0: float, w1: float, w2: float) -> tuple[float, float]:
    """Centred Gram entries of ``t²`` with ``ψ4`` and ``ψ5`` over ``[0, T]`` (as
    :func:`_centred_moments`; the mean of ``t²`` is ``T²/3``)."""
    T3 = T * T * T
    return (
        -T3 * (16.0 * T * w2 + 15.0 * w1) / 180.0,
        -T3 * (-61.0 * T3 * T + 217.0 * T * T * w2 + 217.0 * T * w1 + 105.0 * w0) / 756.0,
    )


def horizontal_stance_maps(
    z_td: float,
    zd_td: float,
    a: float,
    stance_time: float,
    flight_time: float,
    floor: float,
    gravity: float = _G,
) -> StanceMaps:
    """Best-focused horizontal maps of one stance, (6.21)–(6.39).

    The intersection ``x_int - x0 = v0 t + h t² + p4 ψ4 + p5 ψ5`` (see
    :mod:`loco_drake.running.focusing`; ``h = e/2`` of a known perturbation acceleration, module
    docstring) has mean ``m0 v0 + (T²/3) h + m4 p4 + m5 p5`` (6.27) and mean-square deviation
    ``qᵀ G q`` (6.31), ``q = [v0, h, p4, p5]``; both use the exact means ``I_n = T^n/(n+1)``
    of ``t^n``. The focus minimises ``qᵀ G q`` on ``c4 p4 + c5 p5 = R`` (6.35); the foot
    condition then eliminates ``R`` (6.37). ``gravity`` is the effective g' [m/s²].
    """
    T = stance_time
    w0, w1, w2 = (z_td - floor) / a, zd_td / a, -0.5 * gravity / a
    m4, m5, g01, g02, g11, g12, g22 = _centred_moments(T, w0, w1, w2)
    gh4, gh5 = _square_covariances(T, w0, w1, w2)
    m0 = 0.5 * T
    t3 = T * T * T
    t4 = t3 * T
    t5 = t4 * T
    c4 = -t4 - 2.0 * t3 * flight_time
    c5 = -(7.0 / 3.0) * t5 - 5.0 * t4 * flight_time
    cc = c4 * c4 + c5 * c5
    gn0, gn1, gn2 = -g01 * c5 + g02 * c4, -g11 * c5 + g12 * c4, -g12 * c5 + g22 * c4
    den = -c5 * gn1 + c4 * gn2
    beta_v = -gn0 / den
    beta_h = -(-gh4 * c5 + gh5 * c4) / den
    beta_r = -(gn1 * c4 + gn2 * c5) / (cc * den)
    av = (-c5 * beta_v, c4 * beta_v)
    ah = (-c5 * beta_h, c4 * beta_h)
    ar = (c4 / cc - c5 * beta_r, c5 / cc + c4 * beta_r)
    kappa = m4 * ar[0] + m5 * ar[1]
    if abs(kappa) < 1e-12:
        raise InfeasibleError("the foothold does not determine the stance profile")
    mu = m0 + m4 * av[0] + m5 * av[1]
    cf = (ar[0] / kappa, ar[1] / kappa)
    cp = (-cf[0], -cf[1])
    cv = (av[0] - cf[0] * mu, av[1] - cf[1] * mu)
    mu_h = T * T / 3.0 + m4 * ah[0] + m5 * ah[1]
    ce = (0.5 * (ah[0] - cf[0] * mu_h), 0.5 * (ah[1] - cf[1] * mu_h))  # per e = 2 h
    phi = (-t4, -(7.0 / 3.0) * t5)  # φ4(T), φ5(T)
    dphi = (-2.0 * t3, -5.0 * t4)  # φ4'(T), φ5'(T)
    state_map = (
        1.0 + phi[0] * cp[0] + phi[1] * cp[1],
        T + phi[0] * cv[0] + phi[1] * cv[1],
        dphi[0] * cp[0] + dphi[1] * cp[1],
        1.0 + dphi[0] * cv[0] + dphi[1] * cv[1],
    )
    foot_map = (phi[0] * cf[0] + phi[1] * cf[1], dphi[0] * cf[0] + dphi[1] * cf[1])
    accel_map = (
        0.5 * T * T + phi[0] * ce[0] + phi[1] * ce[1],
        T + dphi[0] * ce[0] + dphi[1] * ce[1],
    )
    return StanceMaps(cp, cv, cf, state_map, foot_map, ce, accel_map)


class StancePreview(NamedTuple):
    """One previewed stance: vertical solution, flight after it, horizontal maps."""

    z_td: float
    zd_td: float
    a: float
    zd_to: float
    z_to: float
    flight_time: float
    touchdown_height: float
    safeguard_active: bool
    maps: StanceMaps


def preview_stances(
    first: int,
    z_td: float,
    zd_td: float,
    floors: list,
    stance_times: list,
    apex_heights: list,
    touchdown_heights: list,
    stop_at_end: bool,
    margin: float,
    gravity: float = _G,
    stance_gravity: float | None = None,
) -> list[StancePreview]:
    """Vertical chain and horizontal maps of stances ``first … N-1``, (6.8)–(6.39).

    The apex after stance i is ``floors[i+1] + apex_heights[i]`` (6.15), the floor of the NEXT
    stance (after the last stance: its own floor). The touch-down heights of later stances are
    safeguarded (6.8) against that apex; the first touch-down is the caller's. ``gravity``
    is the effective g' [m/s²] of a known vertical perturbation force (module docstring) in
    the flights, ``stance_gravity`` the one the stance profiles are planned for (None: the
    same).
    """
    g = gravity
    g_s = gravity if stance_gravity is None else stance_gravity
    n = len(floors)
    out = []
    dz_td, active = touchdown_heights[first], False
    for i in range(first, n):
        last = i == n - 1
        T = stance_times[i]
        if last and stop_at_end:
            z_apex = None
        else:
            z_apex = floors[min(i + 1, n - 1)] + apex_heights[i]
        a, u, z_to = vertical_stance(z_td, zd_td, T, z_apex, i, g_s, g)
        if z_apex is None:
            flight, dz_next, active_next = 0.0, 0.0, False
        else:
            dz_des = touchdown_heights[min(i + 1, n - 1)]
            dz_next = min(dz_des, apex_heights[i] - margin)
            active_next = dz_next < dz_des
            fall = sqrt(2.0 * g * (apex_heights[i] - dz_next))
            flight = (u + fall) / g
        maps = horizontal_stance_maps(z_td, zd_td, a, T, flight, floors[i], g_s)
        out.append(StancePreview(z_td, zd_td, a, u, z_to, flight, dz_td, active, maps))
        if not last:
            dz_td, active = dz_next, active_next
            z_td, zd_td = floors[i + 1] + dz_next, -fall
    return out


def frozen_foothold(coefficients, stance_time: float, floor: float) -> list[float]:
    """Foot position (mean intersection (6.27)) of a stance profile (3, 6), as [x, y].

    Same as :func:`loco_drake.running.focusing.intersection_statistics` in closed form. A
    profile planned under a known perturbation acceleration carries it in its ``t²``
    coefficients (``p2 = e/2`` horizontally, ``-g'/2`` vertically; module docstring).
    """
    (x, y, z) = coefficients.tolist() if hasattr(coefficients, "tolist") else coefficients
    a = z[4]
    m4, m5 = _centred_moments(stance_time, (z[0] - floor) / a, z[1] / a, z[2] / a)[:2]
    m0, m2 = 0.5 * stance_time, stance_time * stance_time / 3.0
    return [c[0] + m0 * c[1] + m2 * c[2] + m4 * c[4] + m5 * c[5] for c in (x, y)]
