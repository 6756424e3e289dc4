"""The periodic running gait through equally spaced targets (thesis §6.5, (6.37)–(6.39)).

The terminal constraint of the BID preview asks for a take-off velocity after the last
previewed stance. :func:`periodic_takeoff_gains` gives the take-off velocity of the periodic
gait whose steps alternate between two given steps, so that a preview ending in it does not
bias the footholds of a periodic run; :func:`periodic_perturbation_response` extends it to a
constant perturbation acceleration (the take-off velocity under the push and the lean of the
touch-down into it). The nominal stance is the one of
:class:`~loco_drake.running.bid_controller.BidPlannerParams`: a touch-down after an apex
``Δz_apex - Δz_TD`` above it and a take-off to the same apex.
"""

from __future__ import annotations

from math import sqrt

import numpy as np

from loco_drake.running.bid_params import BidPlannerParams
from loco_drake.running.flight import GRAVITY
from loco_drake.running.preview import horizontal_stance_maps, vertical_stance


def _nominal_stance_maps(params: BidPlannerParams) -> tuple[np.ndarray, np.ndarray, float]:
    """``(S, n, T_f)`` of the nominal periodic stance: the horizontal take-off map ``S``
    (2x2) and perturbation-acceleration map ``n`` (2) of
    :func:`~loco_drake.running.preview.horizontal_stance_maps` for a touch-down after an
    apex ``Δz_apex - Δz_TD`` above it and a take-off to the same apex, and the flight time
    ``T_f`` [s] that follows."""
    fall = sqrt(2.0 * GRAVITY * (params.apex_height - params.touchdown_height))
    a, u, _ = vertical_stance(
        params.touchdown_height, -fall, params.stance_time, params.apex_height
    )
    flight = (u + fall) / GRAVITY
    maps = horizontal_stance_maps(
        params.touchdown_height, -fall, a, params.stance_time, flight, 0.0
    )
    return np.array(maps.state_map).reshape(2, 2), np.array(maps.accel_map), flight


def periodic_takeoff_gains(params: BidPlannerParams) -> tuple[float, float]:
    """Gains ``(c_a, c_b)`` of the periodic take-off velocity ``v_TO = c_a Δ_a + c_b Δ_b``.

    For the nominal stance (touch-down after an apex ``Δz_apex - Δz_TD`` above it, take-off to
    the same apex) the horizontal maps (6.37)–(6.39) give ``TO = S TD + m f``, and the flight
    ``TD' = F TO`` with ``F = [[1, T_f], [0, 1]]``. Relative to its foot the touch-down state
    ``e = TD - [f; 0]`` obeys ``e' = F S e - [Δ; 0]`` (``Δ`` the step to the next foot), so
    a gait whose steps alternate ``Δ_b`` (onto this foot) and ``Δ_a`` (off it) repeats with
    ``e = -(I - (F S)²)⁻¹ (F S [Δ_a; 0] + [Δ_b; 0])`` and leaves with ``v_TO = S[1] e``; per
    horizontal axis, identical for x and y.
    """
    S, _, flight = _nominal_stance_maps(params)
    M = np.array([[1.0, flight], [0.0, 1.0]]) @ S
    A = np.linalg.inv(np.eye(2) - M @ M)
    return float(-(S[1] @ A @ M[:, 0])), float(-(S[1] @ A[:, 0]))


def periodic_perturbation_response(params: BidPlannerParams) -> tuple[float, float]:
    """Response ``(c_e, d_e)`` of the periodic gait of :func:`periodic_takeoff_gains` to a
    constant perturbation acceleration ``e`` [m/s²]: its take-off velocity is
    ``v_TO = c_a Δ_a + c_b Δ_b + c_e e`` and its touch-down CoM moves by ``d_e e`` relative
    to the foot (the lean into the push), per horizontal axis.

    With ``e`` the stance adds ``n e`` to the take-off state (``accel_map`` of
    :func:`~loco_drake.running.preview.horizontal_stance_maps`) and the flight
    ``q e = [T_f²/2; T_f] e``, so ``e' = M e + b e - [Δ; 0]`` with ``M = F S``,
    ``b = F n + q``; the two-step cycle gives ``(I - M²) e = (I + M) b e - M [Δ_a; 0] -
    [Δ_b; 0]``, ``v_TO = S[1] e + n[1] e``. The nominal stance and flight are those of
    :func:`periodic_takeoff_gains` (the vertical effect of ``e`` is neglected here).
    """
    S, n, flight = _nominal_stance_maps(params)
    F = np.array([[1.0, flight], [0.0, 1.0]])
    M = F @ S
    b = F @ n + np.array([0.5 * flight * flight, flight])
    e = np.linalg.solve(np.eye(2) - M @ M, (np.eye(2) + M) @ b)
    return float(S[1] @ e + n[1]), float(e[0])


def periodic_takeoff_perturbation_gain(params: BidPlannerParams) -> float:
    """Gain ``c_e`` of :func:`periodic_perturbation_response`."""
    return periodic_perturbation_response(params)[0]
