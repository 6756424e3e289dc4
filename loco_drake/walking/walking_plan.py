"""DCM references of whole-body walking over heel-to-toe eCMP waypoints, with step adjustment.

eCMP waypoints (§5.3.1, (5.34)) follow the gait of :mod:`loco_drake.walking.gait`: with
``F_j`` the foothold (sole centre) and ``ψ_j`` the yaw of foot ``j``,
``heel_j = F_j + R(ψ_j) [heel_offset, 0, 0]`` and ``toe_j = F_j + R(ψ_j) [toe_offset, 0, 0]``.
The global waypoint sequence and its transitions (durations ``T``, ``T_ds``, ``T_ss``) are

    ``mid(F_0, F_1) ─T→ mid(F_0, F_1)``                        step 0, initial double support
    ``─T_ds→ heel_1 ─T_ss→ toe_1 ─T_ds→ heel_2 ─T_ss→ toe_2 …``  step j: transfer, then roll
    ``─T_ds→ mid(F_{K-2}, F_{K-1}) ─T_ss→ mid(F_{K-2}, F_{K-1})``  final double support,

so the eCMP stays inside the stance sole in single support and crosses between the feet
(toe → next heel) in double support, keeping the leg forces continuous.  Waypoint ``2j``
is ``heel_j`` (reached at ``t_j + T_ds``) and ``2j+1`` is ``toe_j`` (reached at ``t_{j+1}``).

:class:`WalkingDcmPlanner` replans the DCM every call over the receding preview from the
current transition to the end of step ``k + preview_steps`` (terminal constraint: the DCM
stops on the last previewed VRP, (5.42)–(5.43)); a plan whose inputs repeat comes from a
memo, and one whose only change is the adjusted foothold is recomputed from that foothold's
waypoints backwards.

Step adjustment (5.64)–(5.67), during single support of step ``k``: the waypoints of the
next foothold ``F_{k+1}`` (the mask ``{2k+2, 2k+3}``) move by a common ``Δr``; the first
affected transition is the double support of step ``k+1``.  The offset cancels the DCM
error (with respect to the leaning-shifted reference, (5.79)) assumed to persist until then:
``Δr = (ξ - ξ_ref)/α_FA`` (horizontal part).  It is computed each tick from the nominal
(planned) ``F_{k+1}``, so the adjusted foothold returns to the plan as the error decays;
the adjusted foothold is clamped to the reach of the stance foot (no crossing), its height
comes from the ground, and it is frozen ``adjustment_freeze_time`` before touch-down.  For
the final foothold the shifted waypoints are midpoints, which move by half the foot shift.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import check_nonnegative, check_positive
from loco_drake.walking.dcm_plan import DcmPlan, DcmPlanner, step_adjustment_gains
from loco_drake.walking.footstep_generation import FootstepLimits, clamp_foothold
from loco_drake.walking.footsteps import FootstepPlan
from loco_drake.walking.gait import check_gait_plan


@dataclass(frozen=True)
class WalkingPlanParams:
    """Parameters of the whole-body walking DCM planner.

    Attributes:
        dz_vrp: VRP height above the eCMP [m] (mean CoM height above the ground).
        gravity: gravitational acceleration [m/s²].
        heel_offset: heel eCMP waypoint along the foot's x axis from the sole centre [m].
        toe_offset: toe eCMP waypoint along the foot's x axis from the sole centre [m].
        preview_steps: steps previewed beyond the current one (≥ 3).
        k_xi: DCM tracking gain k_ξ [1/s] (5.61), used by the force law of the system.
        step_adjustment: adjust the next foothold in single support (5.64)–(5.67).
        limits: reach and crossing limits of an adjusted foothold.
        adjustment_freeze_time: no adjustment in the last part of the swing [s].
        stance_offset: initial and final eCMP ahead of the feet's midpoint [m] (the
            nominal CoM's ground projection, so the walk starts and ends at rest).
    """

    dz_vrp: float = 0.8
    gravity: float = 9.81
    heel_offset: float = -0.03
    toe_offset: float = 0.05
    preview_steps: int = 3
    k_xi: float = 3.0
    step_adjustment: bool = True
    limits: FootstepLimits = field(default_factory=FootstepLimits)
    adjustment_freeze_time: float = 0.05
    stance_offset: float = 0.0

    def __post_init__(self):
        check_positive("dz_vrp", self.dz_vrp)
        check_positive("gravity", self.gravity)
        check_positive("k_xi", self.k_xi)
        check_nonnegative("adjustment_freeze_time", self.adjustment_freeze_time)
        for name in ("heel_offset", "toe_offset", "stance_offset"):
            if not math.isfinite(getattr(self, name)):
                raise ConfigError(f"{name}={getattr(self, name)!r} must be finite")
        if self.heel_offset > self.toe_offset:
            raise ConfigError(
                f"heel_offset={self.heel_offset!r} must be <= toe_offset={self.toe_offset!r}"
            )
        p = self.preview_steps
        if isinstance(p, bool) or int(p) != p or p < 3:
            raise ConfigError(f"preview_steps={p!r} must be an integer >= 3")

    @property
    def b(self) -> float:
        """DCM time constant ``sqrt(Δz_vrp/g)`` [s]."""
        return math.sqrt(self.dz_vrp / self.gravity)


@dataclass
class WalkingReference:
    """References at one instant (world frame) and the plan they come from.

    Attributes:
        dcm, dcm_rate: ``ξ_ref`` [m] and ``ξ̇_ref`` [m/s] (5.44)–(5.45).
        vrp, ecmp: ``r_vrp,ref`` and ``r_ecmp,ref`` [m] (5.34), (5.38).
        step_index: active step ``k``.
        plan: the receding-preview :class:`DcmPlan`; its time 0 is ``plan_start`` [s].
        first_waypoint: global index of the plan's first waypoint.
        footholds: (K, 3) footholds used [m] (executed and adjusted).
        adjustment: foothold shift applied to ``footholds[k+1]`` this tick [m] (zero if none).
    """

    dcm: np.ndarray
    dcm_rate: np.ndarray
    vrp: np.ndarray
    ecmp: np.ndarray
    step_index: int
    plan: DcmPlan
    plan_start: float
    first_waypoint: int
    footholds: np.ndarray
    adjustment: np.ndarray


def waypoint_times(plan: FootstepPlan) -> np.ndarray:
    """Global time [s] of each of the ``2K`` eCMP waypoints (see the module docstring)."""
    K, T, t_ds = plan.num_steps, plan.step_time, plan.double_support_time
    t_step = plan.start_time + T * np.arange(K + 1)
    times = np.empty(2 * K)
    times[0] = plan.start_time
    times[1::2] = t_step[1:]
    times[2::2] = t_step[1:K] + t_ds
    return times


def ecmp_waypoints(plan: FootstepPlan, footholds, heel_offset: float, toe_offset: float,
                   first: int = 0, last: int | None = None,
                   stance_offset: float = 0.0) -> np.ndarray:
    """eCMP waypoints ``first … last`` (global indices, inclusive) [m], shape (n, 3).

    The initial and final double-support waypoints lie ``stance_offset`` [m] ahead of the
    midpoint of the two feet, along their mean heading (where the robot's CoM stands at
    rest in its nominal posture).
    """
    F = footholds.tolist() if isinstance(footholds, np.ndarray) else list(footholds)
    K = plan.num_steps
    last = 2 * K - 1 if last is None else last
    yaws = plan.yaws
    rows = []
    for g in range(first, last + 1):
        j = g // 2
        if j == 0 or j == K - 1:
            i = 0 if j == 0 else K - 2
            a, b = F[i], F[i + 1]
            yaw = 0.5 * (float(yaws[i]) + float(yaws[i + 1]))
            rows.append((0.5 * (a[0] + b[0]) + stance_offset * math.cos(yaw),
                         0.5 * (a[1] + b[1]) + stance_offset * math.sin(yaw),
                         0.5 * (a[2] + b[2])))
        else:
            off = heel_offset if g % 2 == 0 else toe_offset
            yaw = float(yaws[j])
            f = F[j]
            rows.append((f[0] + off * math.cos(yaw), f[1] + off * math.sin(yaw), f[2]))
    return np.array(rows)


def waypoint_time(plan: FootstepPlan, g: int) -> float:
    """Global time [s] of waypoint ``g`` (one entry of :func:`waypoint_times`)."""
    if g == 0:
        return float(plan.start_time)
    j = g // 2
    if g % 2 == 1:
        return plan.start_time + (j + 1) * plan.step_time
    return plan.start_time + j * plan.step_time + plan.double_support_time


def transition_durations(plan: FootstepPlan, first: int, last: int) -> list:
    """Durations [s] of global transitions ``first … last-1`` (i: waypoint i → i+1)."""
    T, t_ds = plan.step_time, plan.double_support_time
    return [T if i == 0 else (t_ds if i % 2 == 1 else T - t_ds) for i in range(first, last)]


def current_transition(plan: FootstepPlan, t: float) -> int:
    """Global index of the eCMP transition active at ``t`` [s] (clamped)."""
    k = plan.step_index(t)
    if k == 0:
        return 0
    return 2 * k - 1 if t < plan.step_start(k) + plan.double_support_time else 2 * k


class WalkingDcmPlanner:
    """Receding-preview DCM planning over heel-to-toe eCMP waypoints, with step adjustment.

    Stateless: the executed and adjusted footholds are passed in and returned.

    Args:
        params: planner parameters.
        ground_height: ``h(x, y)`` [m] for adjusted footholds (None: keep the planned z).
    """

    def __init__(self, params: WalkingPlanParams | None = None, ground_height=None):
        self.params = WalkingPlanParams() if params is None else params
        self.ground_height = ground_height
        self._planner = DcmPlanner(self.params.dz_vrp, self.params.gravity)
        self._memo: dict = {}  # see _memo_plan

    @property
    def b(self) -> float:
        """DCM time constant [s]."""
        return self._planner.b

    def _window(self, plan: FootstepPlan, t: float):
        k = plan.step_index(t)
        first = current_transition(plan, t)
        last = min(2 * (k + self.params.preview_steps) + 1, 2 * plan.num_steps - 1)
        return k, first, last

    def _plan(self, plan, footholds, first, last) -> DcmPlan:
        p = self.params
        W = ecmp_waypoints(plan, footholds, p.heel_offset, p.toe_offset, first, last,
                           p.stance_offset)
        return self._planner.plan(W, transition_durations(plan, first, last), validate=False)

    #: Plans kept by :meth:`_memo_plan` (a tick needs at most two: nominal and frozen).
    _MEMO_SIZE = 8

    def _memo_plan(self, plan, F, first, last) -> list:
        """``[DcmPlan, adjustment gain or None]`` of :meth:`_plan`, memoised on its inputs.

        Within a step the preview window and the footholds it reads repeat from tick to
        tick (all of them in double support; all but the adjusted one in single support),
        so the plan is built once per step phase.  The key holds the exact foothold
        values, so a hit returns the plan those very numbers give; the gain slot is
        filled by :meth:`_adjusted`.  This is a cache of a pure function: the planner stays
        stateless.
        """
        key = (id(plan), first, last, F.tobytes())
        hit = self._memo.get(key)
        if hit is not None and hit[0] is plan:  # ``is``: an id may be reused
            return hit[1]
        if len(self._memo) >= self._MEMO_SIZE:
            self._memo.clear()
        entry = [self._plan(plan, F, first, last), None]
        self._memo[key] = (plan, entry)
        return entry

    def reference(self, plan: FootstepPlan, t: float, footholds) -> WalkingReference:
        """References at ``t`` [s] over ``footholds`` (K, 3) [m] (no adjustment)."""
        check_gait_plan(plan)
        F = np.asarray(footholds, dtype=float)
        if F.shape != plan.footholds.shape:
            raise ConfigError(f"footholds has shape {F.shape}, expected {plan.footholds.shape}")
        k, first, last = self._window(plan, t)
        return self._sample(plan, t, F, k, first, last, np.zeros(3))

    def _sample(self, plan, t, F, k, first, last, adjustment,
                dcm_plan: DcmPlan | None = None) -> WalkingReference:
        """References at ``t`` of ``dcm_plan`` (default: the memoised plan over ``F``)."""
        if dcm_plan is None:
            dcm_plan = self._memo_plan(plan, F, first, last)[0]
        t0 = waypoint_time(plan, first)
        xi, xid, vrp = dcm_plan.sample(t - t0)
        ecmp = vrp.copy()
        ecmp[2] -= self.params.dz_vrp
        return WalkingReference(xi, xid, vrp, ecmp, k, dcm_plan, t0, first, F, adjustment)

    def update(self, plan: FootstepPlan, t: float, previous_footholds, dcm,
               dcm_shift=None) -> WalkingReference:
        """One tick: merge executed footholds, adjust the next one, return the references.

        Footholds ``0…k`` are taken from ``previous_footholds`` (the last tick's result, which
        may be shorter, e.g. empty at the start) and thereby frozen; foothold ``k+1`` is
        adjusted in single support (module docstring), kept during the freeze time before
        touch-down, and nominal otherwise; later ones are the plan's.

        Args:
            plan: the footstep plan; t: time [s].
            previous_footholds: (M, 3) footholds of the previous tick [m].
            dcm: current DCM ``ξ`` [m].
            dcm_shift: offset of the tracked DCM reference [m], e.g. the leaning shift
                ``-(b²/m) F̂`` of (5.79) (None: zero).
        """
        check_gait_plan(plan)
        prev = np.asarray(previous_footholds, dtype=float).reshape(-1, 3)
        F = np.array(plan.footholds, dtype=float)
        k, first, last = self._window(plan, t)
        m = min(k + 1, len(prev), len(F))
        F[:m] = prev[:m]
        delta = np.zeros(3)
        p = self.params
        in_swing = first == 2 * k and 1 <= k <= plan.num_steps - 2
        if in_swing and p.step_adjustment:
            if t < plan.step_start(k + 1) - p.adjustment_freeze_time:
                nominal = self._memo_plan(plan, F, first, last)
                F[k + 1], delta = self._adjusted(plan, t, k, first, F, nominal, dcm, dcm_shift)
                # the adjusted foothold is new every tick: plan it outside the memo
                return self._sample(plan, t, F, k, first, last, delta,
                                    self._adjusted_plan(plan, F, k, first, last, nominal[0]))
            if len(prev) > k + 1:
                F[k + 1] = prev[k + 1]
        return self._sample(plan, t, F, k, first, last, delta)

    def _adjusted_plan(self, plan, F, k, first, last, nominal: DcmPlan) -> DcmPlan:
        """:meth:`_plan` over ``F`` whose foothold ``k+1`` moved, from the ``nominal`` plan.

        Only the waypoints that read ``F[k+1]`` are recomputed (its heel and toe; for the
        last two footholds also the final midpoints), and the DCM iteration resumes after
        them (:meth:`~loco_drake.walking.dcm_plan.DcmPlanner.replan`): the same numbers as
        a full replan, for less work.
        """
        p = self.params
        g0 = 2 * (k + 1)
        g1 = 2 * plan.num_steps - 1 if k + 1 >= plan.num_steps - 2 else g0 + 1
        rows = ecmp_waypoints(plan, F, p.heel_offset, p.toe_offset, g0, min(g1, last),
                              p.stance_offset)
        return self._planner.replan(nominal, g0 - first, rows)

    def _adjusted(self, plan, t, k, first, F, nominal: list, dcm, dcm_shift):
        """Adjusted ``F_{k+1}`` and its shift (5.64)–(5.67), clamped to the reach.

        ``nominal`` is the memo entry ``[plan, gain]`` of the unadjusted footholds ``F``.
        """
        p = self.params
        dcm_plan, alpha = nominal
        if alpha is None:  # the gain depends on the nominal plan only: once per step
            mask = np.zeros(dcm_plan.ecmp_waypoints.shape[0], dtype=bool)
            mask[2 * k + 2 - first: 2 * k + 4 - first] = True
            alpha = nominal[1] = float(step_adjustment_gains(dcm_plan, mask)[2 * k + 1 - first])
        target = dcm_plan.sample_floats(t - waypoint_time(plan, first))[0]
        if dcm_shift is not None:
            target = [target[i] + dcm_shift[i] for i in range(3)]
        gain = alpha * (0.5 if k + 1 == plan.num_steps - 1 else 1.0)
        nominal_target = F[k + 1].tolist()
        moved = [nominal_target[0] + (dcm[0] - target[0]) / gain,
                 nominal_target[1] + (dcm[1] - target[1]) / gain, nominal_target[2]]
        new = clamp_foothold(F[k], plan.yaws[k], moved, plan.sides[k + 1], p.limits)
        if self.ground_height is not None:
            new[2] = float(self.ground_height(new[0], new[1]))
        return new, new - F[k + 1]
