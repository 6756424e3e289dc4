"""The inputs of one BID replanning, validated on construction (thesis §6.4.3, §6.5).

:class:`BidInputs` holds everything :func:`~loco_drake.running.bid_plan.plan_bid_inputs`
plans from: the measured CoM state and gait phase, the previewed stances (floors, stance
times, apex and touch-down heights, foot targets), the terminal constraint and the known
perturbation. Construction checks shapes, finiteness and the physical consistency, and
stores the values normalised (per-stance scalars broadcast to (N,) arrays).
"""

from __future__ import annotations

from dataclasses import KW_ONLY, dataclass, field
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
    """Planner inputs of one tick, validated and normalised on construction.

    Positional up to ``terminal``, the rest by keyword. After construction the per-stance
    fields are float arrays of shape (N,), the scalars floats, and
    ``perturbation_acceleration`` a 3-tuple of floats (zeros for None).

    Attributes:
        com_position: measured CoM position [m], (3,).
        com_velocity: measured CoM velocity [m/s], (3,).
        phase: ``"flight"`` or ``"stance"``.
        time_in_phase: time since the last take-off (flight) or touch-down (stance) [s].
        floor_heights: floor height of each previewed stance [m], (N,), N ≥ 2.
        stance_times: stance durations T_s,i [s], scalar or (N,).
        apex_heights: apex height after stance i above the floor of stance i+1 (after the
            last: above its own floor), Δz_apex [m], scalar or (N,).
        touchdown_heights: desired CoM height above the floor at touch-down Δz_TD [m],
            scalar or (N,).
        desired_footholds: horizontal foot targets [m], (N, 2); the free one (index 0 in
            flight, 1 in stance) is only used for the default terminal velocity; in stance,
            index 0 is the current stance foot.
        terminal: ``"stop"`` or ``"velocity"`` (see :mod:`loco_drake.running.bid_plan`).
        terminal_velocity: horizontal take-off velocity after the last stance [m/s], (2,),
            for ``terminal="velocity"``; default (None) from the targets' spacing.
        current_stance_coefficients: the frozen profile of the current stance (3, 6), i.e.
            ``plan.coefficients[0]`` of a plan made at or after touch-down; required in stance
            when ``time_in_phase > 0``. At touch-down (``time_in_phase == 0``) it is computed
            from the measured state and ``desired_footholds[0]``. Ignored (None) in flight.
        min_apex_above_touchdown: safeguard margin Δz_apex,TD,min of (6.8) [m].
        max_leg_length: if given, a previewed foothold farther than this from the CoM at its
            touch-down [m] raises :class:`~loco_drake.errors.InfeasibleError`.
        propagate_velocity_error: stance feedback variant, see
            :func:`~loco_drake.running.stance_profiles.stance_feedback_takeoff`.
        perturbation_acceleration: known perturbation force over the mass, ``F_p/m``
            [m/s²], (3,), constant over the preview (see :mod:`loco_drake.running.bid_plan`);
            None: zero. Its vertical component must be below g.
        stance_perturbation_share: share in [0, 1] of the perturbation the stance profiles
            are planned for; the flights always use all of it.
        stance_perturbation: derived, ``stance_perturbation_share * perturbation_acceleration``
            [m/s²], the perturbation the stance profiles are planned for.

    Raises:
        ConfigError: naming the offending field and value (shape, NaN, T_s ≤ 0, apex not
            above touch-down, ...).
    """

    com_position: np.ndarray
    com_velocity: np.ndarray
    phase: str
    time_in_phase: float
    floor_heights: np.ndarray
    stance_times: float | np.ndarray
    apex_heights: float | np.ndarray
    touchdown_heights: float | np.ndarray
    desired_footholds: np.ndarray
    terminal: str = "stop"
    _: KW_ONLY
    terminal_velocity: np.ndarray | None = None
    current_stance_coefficients: np.ndarray | None = None
    min_apex_above_touchdown: float = 0.02
    max_leg_length: float | None = None
    propagate_velocity_error: bool = False
    perturbation_acceleration: tuple | np.ndarray | None = None
    stance_perturbation_share: float = 1.0
    stance_perturbation: tuple = field(init=False, repr=False)

    def __post_init__(self) -> None:
        position = _array("com_position", self.com_position, (3,))
        velocity = _array("com_velocity", self.com_velocity, (3,))
        phase, terminal = self.phase, self.terminal
        check_choice("phase", phase, PHASES)
        check_choice("terminal", terminal, TERMINALS)
        time_in_phase = self.time_in_phase
        t_phase = check_nonnegative("time_in_phase", time_in_phase)
        floors = _array("floor_heights", self.floor_heights, (None,))
        n = floors.shape[0]
        if n < 2:
            raise ConfigError(f"floor_heights has {n} entries; the preview needs N >= 2 stances")
        t_s = _per_stance("stance_times", self.stance_times, n)
        apex = _per_stance("apex_heights", self.apex_heights, n)
        td = _per_stance("touchdown_heights", self.touchdown_heights, n)
        _check_all_positive("stance_times", t_s)
        _check_all_positive("touchdown_heights", td)
        td_list = td.tolist()
        for i, v in enumerate(apex.tolist()):
            j = min(i + 1, n - 1)
            if not v > td_list[j]:
                raise ConfigError(
                    f"apex_heights[{i}]={v!r} must be above touchdown_heights[{j}]={td_list[j]!r}"
                )
        feet = _array("desired_footholds", self.desired_footholds, (n, 2))
        v_term = None
        if self.terminal_velocity is not None:
            v_term = _array("terminal_velocity", self.terminal_velocity, (2,))
        margin = check_positive("min_apex_above_touchdown", self.min_apex_above_touchdown)
        leg = self.max_leg_length
        if leg is not None:
            leg = check_positive("max_leg_length", leg)
        frozen = None
        if phase == "stance":
            if t_phase > t_s[0] * (1.0 + 1e-9):
                raise ConfigError(
                    f"time_in_phase={time_in_phase!r} exceeds stance_times[0]={t_s[0]!r}"
                )
            if self.current_stance_coefficients is not None:
                frozen = _array("current_stance_coefficients", self.current_stance_coefficients,
                                (3, 6))
            elif t_phase > 0.0:
                raise ConfigError(
                    f"current_stance_coefficients is required in stance at time_in_phase="
                    f"{time_in_phase!r} > 0 (pass plan.coefficients[0] of the touch-down plan)"
                )
        perturbation = (0.0, 0.0, 0.0)
        if self.perturbation_acceleration is not None:
            perturbation = tuple(
                _array("perturbation_acceleration", self.perturbation_acceleration, (3,)).tolist()
            )
            if not perturbation[2] < GRAVITY:
                raise ConfigError(
                    f"perturbation_acceleration={list(perturbation)!r} [m/s²]: the vertical "
                    f"component must be < g = {GRAVITY} (the CoM must fall in flight)"
                )
        share = check_fraction("stance_perturbation_share", self.stance_perturbation_share)
        # frozen: store the normalised values (one dict update, this runs every control tick)
        self.__dict__.update(
            com_position=position,
            com_velocity=velocity,
            time_in_phase=t_phase,
            floor_heights=floors,
            stance_times=t_s,
            apex_heights=apex,
            touchdown_heights=td,
            desired_footholds=feet,
            terminal_velocity=v_term,
            current_stance_coefficients=frozen,
            min_apex_above_touchdown=margin,
            max_leg_length=leg,
            propagate_velocity_error=bool(self.propagate_velocity_error),
            perturbation_acceleration=perturbation,
            stance_perturbation_share=share,
            stance_perturbation=tuple(share * v for v in perturbation),
        )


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
