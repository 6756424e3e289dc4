"""DCM walking of a point mass on two massless point feet (thesis §5.4.1).

Each step has a constant eCMP reference at its foothold and the transitions between steps are
instantaneous.  The controller

1. plans the DCM over a receding preview of constant VRPs with the terminal constraint
   ``ξ_end,last = r_vrp,last`` (backward iteration 5.42–5.43 with ``Δr = 0``);
2. tracks it with the 3D DCM law (5.61–5.63), including the observer's perturbation
   estimate for leaning (5.86);
3. projects the desired eCMP onto the actuated direction, the line CoM → stance foot, with
   free fall when it would pull (5.87);
4. adjusts the next foothold (§5.4.1): the state at the coming transition is predicted, the
   constant VRP that carries the DCM from there to the planned end-of-step DCM is computed,
   and the target is where the line from the predicted CoM through its eCMP meets the ground.

The prediction in step 4 holds the current DCM error (with respect to the leaning-shifted
reference, 5.79–5.80) constant until the transition, the same assumption as (5.67), and
integrates the CoM dynamics ``ẋ = (ξ − x)/b`` over that DCM analytically.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import check_positive
from loco_drake.walking.footsteps import FootstepPlan
from loco_drake.walking.step_adjustment import adjusted_foothold, project_ecmp_point_foot
from loco_drake.walking.tracking import desired_external_force

_Z = np.array([0.0, 0.0, 1.0])

#: Accuracy of the adjusted foothold's ground intersection [m].
FOOTHOLD_TOLERANCE = 1e-6


@dataclass
class PointFootWalkingParams:
    """Parameters of point-foot DCM walking.

    Attributes:
        mass: point mass [kg].
        dz_vrp: VRP height above the eCMP [m] (the mean CoM height over the ground).
        gravity: gravitational acceleration [m/s²].
        k_xi: DCM tracking gain [1/s] (5.61).
        preview_steps: number of steps previewed beyond the current one (≥ 2).
        step_adjustment: adjust the next foothold (§5.4.1).
        max_reach: largest distance from the predicted CoM to an adjusted foothold [m].
    """

    mass: float = 60.0
    dz_vrp: float = 0.8
    gravity: float = 9.81
    k_xi: float = 4.0
    preview_steps: int = 4
    step_adjustment: bool = True
    max_reach: float = 1.4

    def __post_init__(self):
        for name in ("mass", "dz_vrp", "gravity", "k_xi", "max_reach"):
            check_positive(name, getattr(self, name))
        if int(self.preview_steps) != self.preview_steps or self.preview_steps < 2:
            raise ConfigError(f"preview_steps={self.preview_steps!r} must be an integer >= 2")

    @property
    def b(self) -> float:
        """DCM time constant ``sqrt(Δz_vrp / g)`` [s]."""
        return float(np.sqrt(self.dz_vrp / self.gravity))


@dataclass
class PointFootWalkingOutput:
    """One control tick's result (all world frame)."""

    step_index: int
    leg_force: np.ndarray  # force of the stance leg on the CoM [N]
    stance_foot: np.ndarray  # [m]
    dcm: np.ndarray  # [m]
    dcm_ref: np.ndarray  # [m]
    vrp_ref: np.ndarray  # [m]
    ecmp_desired: np.ndarray  # before the point-foot projection [m]
    ecmp_feasible: np.ndarray  # after the projection (5.87) [m]
    next_foothold: np.ndarray  # the (adjusted) target of the next step [m]


def constant_vrp_dcm_ends(vrps: np.ndarray, step_time: float, b: float) -> np.ndarray:
    """DCM at the end of each constant-VRP step, backward iteration (5.42–5.43).

    Over a step with constant VRP ``v`` the DCM obeys ``ξ(t) = v + e^{(t−T)/b}(ξ_end − v)``,
    so ``ξ_ini = v + e^{−T/b}(ξ_end − v)`` and ``ξ_end,j−1 = ξ_ini,j``; the last step ends at
    rest on its VRP (terminal constraint).

    Args:
        vrps: (n, 3) VRP of each previewed step [m].
        step_time: duration of each step [s].
        b: DCM time constant [s].

    Returns:
        (n, 3) DCM at the end of each step [m].
    """
    a = np.exp(-step_time / b)
    ends = np.empty_like(vrps)
    ends[-1] = vrps[-1]
    for j in range(len(vrps) - 1, 0, -1):
        ends[j - 1] = vrps[j] + a * (ends[j] - vrps[j])
    return ends


def predict_transition_state(
    x: np.ndarray, dcm_error: np.ndarray, vrp: np.ndarray, dcm_end: np.ndarray,
    time_in_step: float, step_time: float, b: float,
) -> tuple[np.ndarray, np.ndarray]:
    """CoM and DCM at the end of the current step, holding the DCM error constant.

    With ``ξ(s) = v + e^{(s−T)/b}(ξ_end − v) + Δξ`` the CoM dynamics ``ẋ = (ξ − x)/b``
    (5.25) integrate in closed form:
    ``x(s) = v + Δξ + ½ c e^{(s−T)/b} + K e^{−(s−τ)/b}``, ``c = ξ_end − v``.

    Returns:
        ``(x_end, xi_end)`` predicted at ``s = T`` [m].
    """
    c = dcm_end - vrp
    base = vrp + dcm_error
    k = x - base - 0.5 * c * np.exp((time_in_step - step_time) / b)
    x_end = base + 0.5 * c + k * np.exp(-(step_time - time_in_step) / b)
    return x_end, dcm_end + dcm_error


class PointFootWalkingController:
    """Stateless control law; the step index and adjusted footholds are passed in and out.

    The footstep plan (planned footholds and timing, instantaneous transitions) is passed to
    each call, so a footstep source may change it between ticks.

    Args:
        params: controller parameters.
        ground_height: callable ``h(x, y)`` of the 3D ground [m], vectorised.
    """

    def __init__(self, params: PointFootWalkingParams, ground_height):
        self.params = params
        self.ground_height = ground_height
        self._b = params.b
        self._dz = params.dz_vrp * _Z

    def reference(
        self, plan: FootstepPlan, t: float, footholds: np.ndarray
    ) -> tuple[int, float, np.ndarray, ...]:
        """Step index, time in step, and the DCM plan of the current step at time ``t``.

        The current step uses its executed foothold; later steps their planned ones.

        Returns:
            ``(k, tau, vrp_k, dcm_end_k, dcm_end_next, xi_ref, xi_ref_dot)``.
        """
        T, b = plan.step_time, self._b
        k = plan.step_index(t)
        tau = min(max(t - plan.step_start(k), 0.0), T)
        last = min(k + self.params.preview_steps, plan.num_steps - 1)
        vrps = plan.footholds[k : last + 1] + self._dz
        vrps[0] = footholds[k] + self._dz
        ends = constant_vrp_dcm_ends(vrps, T, b)
        vrp = vrps[0]
        xi_ref = vrp + np.exp((tau - T) / b) * (ends[0] - vrp)
        xi_ref_dot = (xi_ref - vrp) / b
        end_next = ends[1] if len(ends) > 1 else ends[0]
        return k, tau, vrp, ends[0], end_next, xi_ref, xi_ref_dot

    def control(
        self, plan: FootstepPlan, t: float, x: np.ndarray, xd: np.ndarray, footholds: np.ndarray,
        perturbation_estimate: np.ndarray | None = None,
    ) -> PointFootWalkingOutput:
        """One control tick.  ``footholds`` (K, 3) is updated in place for the next step.

        Args:
            plan: the footstep plan; t: time [s]; x, xd: CoM position [m] and velocity [m/s];
            footholds: executed/adjusted footholds, modified in place (next step's target);
            perturbation_estimate: observer estimate ``F̂`` [N] (None: no leaning).
        """
        p, b = self.params, self._b
        f_hat = np.zeros(3) if perturbation_estimate is None else perturbation_estimate
        k, tau, vrp, dcm_end, dcm_end_next, xi_ref, _ = self.reference(plan, t, footholds)
        xi = x + b * xd
        f_ext = desired_external_force(
            x, xi, xi_ref, vrp, b, p.k_xi, p.mass, p.gravity, f_perturb=f_hat
        )
        ecmp_des = x - (b * b / p.mass) * f_ext
        foot = footholds[k]
        ecmp_feas = project_ecmp_point_foot(x, foot, ecmp_des)
        leg_force = (p.mass / (b * b)) * (x - ecmp_feas)
        if p.step_adjustment and k + 1 < plan.num_steps:
            shifted_ref = xi_ref - (b * b / p.mass) * f_hat
            footholds[k + 1] = self._adjust(
                x, xi - shifted_ref, vrp, dcm_end, dcm_end_next, tau, plan.step_time,
                footholds[k + 1],
            )
        next_foothold = footholds[min(k + 1, plan.num_steps - 1)].copy()
        return PointFootWalkingOutput(
            k, leg_force, foot.copy(), xi, xi_ref, vrp, ecmp_des, ecmp_feas, next_foothold
        )

    def _adjust(self, x, dcm_error, vrp, dcm_end, dcm_end_next, tau, T, previous):
        """Adjusted next foothold (§5.4.1); keeps ``previous`` when no ground is in reach."""
        p, b = self.params, self._b
        x_end, xi_end = predict_transition_state(x, dcm_error, vrp, dcm_end, tau, T, b)
        try:
            return adjusted_foothold(
                x_end, xi_end, dcm_end_next, T, b, p.dz_vrp, self.ground_height,
                max_reach=p.max_reach, tol=FOOTHOLD_TOLERANCE,
            )
        except ConfigError:
            return previous
