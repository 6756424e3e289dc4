"""Validation of the inputs of :func:`loco_drake.running.bid_plan.plan_bid`."""

from __future__ import annotations

from dataclasses import dataclass
from math import isfinite

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.running.flight import GRAVITY
from loco_drake.tools.validation import (
    as_finite_array,
    check_choice,
    check_fraction,
    check_nonnegative,
    check_positive,
)

PHASES = ("flight", "stance")
TERMINALS = ("stop", "velocity")


@dataclass(frozen=True)
class BidInputs:
    """Validated planner inputs; per-stance arrays have shape (N,)."""

    position: np.ndarray
    velocity: np.ndarray
    phase: str
    time_in_phase: float
    floor_heights: np.ndarray
    stance_times: np.ndarray
    apex_heights: np.ndarray
    touchdown_heights: np.ndarray
    desired_footholds: np.ndarray
    terminal: str
    terminal_velocity: np.ndarray | None
    current_stance_coefficients: np.ndarray | None
    min_apex_above_touchdown: float
    max_leg_length: float | None
    propagate_velocity_error: bool
    perturbation: tuple = (0.0, 0.0, 0.0)  # e = F_p/m [m/s²] (flights)
    stance_perturbation: tuple = (0.0, 0.0, 0.0)  # share * e [m/s²] (stance profiles)


def _array(name: str, value, shape: tuple | None = None) -> np.ndarray:
    """Fast path of :func:`as_finite_array` for the per-tick call; the helper reports errors."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if (
        arr is not None
        and all(map(isfinite, arr.ravel().tolist()))
        and (
            shape is None
            or (
                arr.ndim == len(shape)
                and all(s is None or s == a for s, a in zip(shape, arr.shape))
            )
        )
    ):
        return arr
    return as_finite_array(name, value, shape)


def _per_stance(name: str, value, n: int) -> np.ndarray:
    arr = _array(name, value)
    if arr.ndim == 0:
        return np.full(n, float(arr))
    if arr.shape != (n,):
        raise ConfigError(f"{name} has shape {arr.shape}, expected () or ({n},)")
    return arr


def _check_all_positive(name: str, arr: np.ndarray) -> None:
    for i, v in enumerate(arr.tolist()):
        if not v > 0.0:
            raise ConfigError(f"{name}[{i}]={v!r} must be > 0")


def validate_inputs(
    com_position,
    com_velocity,
    phase,
    time_in_phase,
    floor_heights,
    stance_times,
    apex_heights,
    touchdown_heights,
    desired_footholds,
    terminal,
    terminal_velocity,
    current_stance_coefficients,
    min_apex_above_touchdown,
    max_leg_length,
    propagate_velocity_error=False,
    perturbation_acceleration=None,
    stance_perturbation_share=1.0,
) -> BidInputs:
    """Check shapes, finiteness and the physical consistency of the planner inputs.

    Raises:
        ConfigError: naming the offending field and value.
    """
    position = _array("com_position", com_position, (3,))
    velocity = _array("com_velocity", com_velocity, (3,))
    check_choice("phase", phase, PHASES)
    check_choice("terminal", terminal, TERMINALS)
    t_phase = check_nonnegative("time_in_phase", time_in_phase)
    floors = _array("floor_heights", floor_heights, (None,))
    n = floors.shape[0]
    if n < 2:
        raise ConfigError(f"floor_heights has {n} entries; the preview needs N >= 2 stances")
    t_s = _per_stance("stance_times", stance_times, n)
    apex = _per_stance("apex_heights", apex_heights, n)
    td = _per_stance("touchdown_heights", touchdown_heights, n)
    _check_all_positive("stance_times", t_s)
    _check_all_positive("touchdown_heights", td)
    td_list = td.tolist()
    for i, v in enumerate(apex.tolist()):
        j = min(i + 1, n - 1)
        if not v > td_list[j]:
            raise ConfigError(
                f"apex_heights[{i}]={v!r} must be above touchdown_heights[{j}]={td_list[j]!r}"
            )
    feet = _array("desired_footholds", desired_footholds, (n, 2))
    v_term = None
    if terminal_velocity is not None:
        v_term = _array("terminal_velocity", terminal_velocity, (2,))
    margin = check_positive("min_apex_above_touchdown", min_apex_above_touchdown)
    leg = None if max_leg_length is None else check_positive("max_leg_length", max_leg_length)
    frozen = None
    if phase == "stance":
        if t_phase > t_s[0] * (1.0 + 1e-9):
            raise ConfigError(f"time_in_phase={time_in_phase!r} exceeds stance_times[0]={t_s[0]!r}")
        if current_stance_coefficients is not None:
            frozen = _array("current_stance_coefficients", current_stance_coefficients, (3, 6))
        elif t_phase > 0.0:
            raise ConfigError(
                f"current_stance_coefficients is required in stance at time_in_phase="
                f"{time_in_phase!r} > 0 (pass plan.coefficients[0] of the touch-down plan)"
            )
    perturbation = (0.0, 0.0, 0.0)
    if perturbation_acceleration is not None:
        perturbation = tuple(
            _array("perturbation_acceleration", perturbation_acceleration, (3,)).tolist()
        )
        if not perturbation[2] < GRAVITY:
            raise ConfigError(
                f"perturbation_acceleration={list(perturbation)!r} [m/s²]: the vertical "
                f"component must be < g = {GRAVITY} (the CoM must fall in flight)"
            )
    share = check_fraction("stance_perturbation_share", stance_perturbation_share)
    stance_perturbation = tuple(share * v for v in perturbation)
    return BidInputs(
        position,
        velocity,
        phase,
        t_phase,
        floors,
        t_s,
        apex,
        td,
        feet,
        terminal,
        v_term,
        frozen,
        margin,
        leg,
        bool(propagate_velocity_error),
        perturbation,
        stance_perturbation,
    )
