"""Running gait parameters of a whole-body model, scaled from the thesis' TORO values.

The thesis runs TORO with ``f_flight = 0.7``, ``Δx_stride,max = 1.4 m``,
``l_leg,TD,max = 0.86 m``, ``Δz_TD,nominal = 0.86 m`` and ``Δz_TD,apex,nominal = 0.06 m``
(§6.8.2, with its torque limits off). :func:`scaled_gait_design` maps the lengths to another
model by the ratio of its CoM–sole distance with straight legs to TORO's (taken equal to
TORO's ``l_leg,TD,max / touchdown_leg_ratio``), keeps the apex height (a time scale of the
flight, (6.47)) and takes the flight fraction as given: a high flight fraction means short
stances and large leg forces (the mean stance force is ``m g / (1 - f_flight)``), so a model
with torque limits needs a lower one.

:func:`running_gait_for_speed` validates the commanded speed and applies the gait design
(6.47)–(6.52).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from loco_drake.errors import ConfigError, InfeasibleError
from loco_drake.running.feasibility import GaitDesignConfig, RunningGait, design_gait
from loco_drake.tools.validation import check_positive

#: Smallest apex above touch-down a gait may have [m] (the planner's safeguard margin (6.8)).
MIN_APEX_ABOVE_TOUCHDOWN = 0.02

#: TORO's running parameters of §6.8.2.
TORO_GAIT = GaitDesignConfig(
    flight_fraction=0.7,
    max_stride=1.4,
    max_touchdown_leg_length=0.86,
    nominal_touchdown_height=0.86,
    nominal_apex_above_touchdown=0.06,
)


@dataclass(frozen=True)
class GaitScaling:
    """How the TORO gait is mapped to a model.

    Attributes:
        flight_fraction: f_flight used on the model [-].
        touchdown_leg_ratio: l_leg,TD,max as a fraction of the model's straight-leg
            CoM–sole distance [-] (TORO's 0.86 m is read as this fraction of its own).
        apex_above_touchdown: Δz_TD,apex,nominal [m].
    """

    flight_fraction: float = 0.5
    touchdown_leg_ratio: float = 0.97
    apex_above_touchdown: float = 0.06

    def __post_init__(self) -> None:
        f = check_positive("flight_fraction", self.flight_fraction)
        if not f < 1.0:
            raise ConfigError(f"flight_fraction={f!r} must be < 1")
        r = check_positive("touchdown_leg_ratio", self.touchdown_leg_ratio)
        if not r <= 1.0:
            raise ConfigError(f"touchdown_leg_ratio={r!r} must be <= 1")
        check_positive("apex_above_touchdown", self.apex_above_touchdown)


def scaled_gait_design(straight_leg_length: float, scaling: GaitScaling) -> GaitDesignConfig:
    """TORO's gait design parameters scaled to a model.

    Args:
        straight_leg_length: the model's CoM–sole distance with straight legs [m].
        scaling: flight fraction, leg ratio and apex height.

    Returns:
        ``l_leg,TD,max = Δz_TD,nominal = ratio · straight_leg_length`` and
        ``Δx_stride,max = 1.4 m · l_leg,TD,max / 0.86 m``.
    """
    leg = scaling.touchdown_leg_ratio * check_positive("straight_leg_length", straight_leg_length)
    scale = leg / TORO_GAIT.max_touchdown_leg_length
    return GaitDesignConfig(
        flight_fraction=scaling.flight_fraction,
        max_stride=TORO_GAIT.max_stride * scale,
        max_touchdown_leg_length=leg,
        nominal_touchdown_height=leg,
        nominal_apex_above_touchdown=scaling.apex_above_touchdown,
    )


def running_gait_for_speed(config: GaitDesignConfig, speed: float) -> RunningGait:
    """The gait design (6.47)–(6.52) for ``speed`` [m/s].

    Raises:
        ConfigError: a negative or non-finite speed.
        InfeasibleError: a speed the design cannot make feasible (names the limit): the
            stride limit leaves no apex above the safeguard margin, or the stance travel
            needs a touch-down height below half the leg.
    """
    if not (isinstance(speed, (int, float)) and math.isfinite(speed)) or speed < 0.0:
        raise ConfigError(f"speed={speed!r} must be a finite number >= 0 [m/s]")
    gait = design_gait(config, float(speed))
    apex = gait.apex_height - gait.touchdown_height
    if apex <= MIN_APEX_ABOVE_TOUCHDOWN:
        v_max = config.flight_fraction * config.max_stride / math.sqrt(
            8.0 * MIN_APEX_ABOVE_TOUCHDOWN / 9.81)
        raise InfeasibleError(
            f"speed={speed!r} m/s is infeasible: max_stride={config.max_stride:.3f} m leaves an "
            f"apex {apex:.4f} m above touch-down (6.49), not above the safeguard margin "
            f"{MIN_APEX_ABOVE_TOUCHDOWN} m (limit: {v_max:.2f} m/s)")
    if gait.touchdown_height <= 0.5 * config.max_touchdown_leg_length:
        raise InfeasibleError(
            f"speed={speed!r} m/s is infeasible: the touch-down height "
            f"{gait.touchdown_height:.3f} m falls below half max_touchdown_leg_length="
            f"{config.max_touchdown_leg_length:.3f} m (stance travel {speed * gait.stance_time:.3f}"
            f" m per step)"
        )
    return gait
