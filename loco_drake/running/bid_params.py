"""Parameters of the per-tick BID running controller (thesis §6.3–6.6, §6.8.1)."""

from __future__ import annotations

from dataclasses import dataclass
from math import sqrt

from loco_drake.errors import ConfigError
from loco_drake.running.flight import GRAVITY
from loco_drake.tools.validation import (
    check_choice,
    check_fraction,
    check_nonnegative,
    check_positive,
)

TERMINALS = ("stop", "velocity", "periodic")


@dataclass
class BidPlannerParams:
    """Parameters of the point-mass BID running controller.

    Attributes:
        mass: CoM mass m [kg].
        stance_time: T_s [s].
        touchdown_height: Δz_TD, CoM height above the floor at touch-down [m].
        apex_height: Δz_apex, apex height above the floor of the next stance [m].
        num_stances: previewed stance phases N (≥ 2).
        terminal: terminal constraint of the preview: ``"stop"`` (the thesis' full stop),
            ``"velocity"`` (take-off velocity from the targets' spacing, see
            :class:`~loco_drake.running.bid_inputs.BidInputs`) or ``"periodic"`` (the
            take-off velocity of the periodic gait through the targets,
            :func:`~loco_drake.running.periodic_gait.periodic_takeoff_gains`).
        min_apex_above_touchdown: safeguard margin Δz_apex,TD,min of (6.8) [m].
        project_to_leg: command the point-foot projection (6.46) instead of F_ext,des.
        max_touchdown_leg_length: if set, the touch-down height reduction (6.53) [m].
        propagate_velocity_error: stance-feedback variant of (6.43).
        stance_from_flight_plan: at a touch-down, keep the stance profile that the last
            flight plan made for it, from the ballistic touch-down state it predicted, with
            the predicted touch-down instant as the profile's time origin; False: plan the
            stance from the CoM state of the first stance tick. A touch-down detected up to
            a period late then misses only the start of a force that begins at zero, instead
            of starting a new profile from a later, lower state (for a point foot placed at
            the aim point: a leg that is not placed there contradicts the profile).
        period: control period [s].
        replan_period: the preview is solved again at most this often [s] between the
            events that always replan (a touch-down, a take-off, a stance without a frozen
            profile, a failed plan); in between, each tick samples the last plan, whose
            times are absolute. 0: every tick (the thesis' per-tick replanning).
        swing_height: height of the swing-foot arc [m] (visual only).
        preview_perturbation: plan with an estimate of the perturbation force passed to
            :meth:`BidRunningController.step` as a known force, constant over the preview
            (``perturbation_acceleration`` of :class:`~loco_drake.running.bid_inputs.BidInputs`);
            False: the estimate is ignored by the plan.
        preview_stance_share: share in [0, 1] of that estimate the stance profiles lean
            into (``stance_perturbation_share`` of
            :class:`~loco_drake.running.bid_inputs.BidInputs`; the rest is left to the sole's
            centre of pressure); the flights use all of it.
        reference_leash: if set, ``(along, across)`` [m]: at every touch-down the joystick
            reference is moved so that the measured CoM stays within these distances of
            where the nominal gait puts it (:func:`~loco_drake.running.leash_reference_offset`);
            the target source must have a ``reference`` (a
            :class:`~loco_drake.running.joystick_targets.JoystickReference`). None: the
            time-anchored reference of §6.8.2.
    """

    mass: float = 50.0  # [kg]
    stance_time: float = 0.25  # [s]
    touchdown_height: float = 0.9  # [m]
    apex_height: float = 1.0  # [m]
    num_stances: int = 3
    terminal: str = "periodic"
    min_apex_above_touchdown: float = 0.02  # [m]
    project_to_leg: bool = True
    max_touchdown_leg_length: float | None = None  # [m]
    propagate_velocity_error: bool = False
    stance_from_flight_plan: bool = False
    period: float = 1e-3  # [s]
    replan_period: float = 0.0  # [s]
    swing_height: float = 0.1  # [m]
    preview_perturbation: bool = True
    preview_stance_share: float = 1.0
    reference_leash: tuple | None = None  # [m] (along, across)

    def __post_init__(self) -> None:
        for name in (
            "mass",
            "stance_time",
            "touchdown_height",
            "apex_height",
            "min_apex_above_touchdown",
            "period",
        ):
            check_positive(name, getattr(self, name))
        check_nonnegative("replan_period", self.replan_period)
        check_choice("terminal", self.terminal, TERMINALS)
        check_fraction("preview_stance_share", self.preview_stance_share)
        if int(self.num_stances) != self.num_stances or self.num_stances < 2:
            raise ConfigError(f"num_stances={self.num_stances!r} must be an integer >= 2")
        if not self.apex_height - self.touchdown_height > self.min_apex_above_touchdown:
            raise ConfigError(
                f"apex_height={self.apex_height!r} must exceed touchdown_height="
                f"{self.touchdown_height!r} by more than min_apex_above_touchdown"
            )
        if self.max_touchdown_leg_length is not None:
            check_positive("max_touchdown_leg_length", self.max_touchdown_leg_length)
        if self.reference_leash is not None:
            leash = tuple(self.reference_leash)
            if len(leash) != 2 or not all(
                isinstance(v, (int, float)) and v >= 0.0 for v in leash
            ):
                raise ConfigError(
                    f"reference_leash={self.reference_leash!r} must be None or two numbers "
                    ">= 0 (along, across) [m]"
                )

    @property
    def flight_time(self) -> float:
        """Nominal flight time on flat ground, ``2 sqrt(2 (Δz_apex - Δz_TD) / g)`` [s] (6.47)."""
        return 2.0 * sqrt(2.0 * (self.apex_height - self.touchdown_height) / GRAVITY)

    @property
    def stride_time(self) -> float:
        """Nominal T_s + T_f [s]."""
        return self.stance_time + self.flight_time
