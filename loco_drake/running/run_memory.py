"""What the per-tick BID running control remembers between ticks, and the stance force it
commands from it (thesis §6.4.3, (6.44)–(6.46)).

:class:`RunMemory` is the immutable state of
:class:`~loco_drake.running.bid_controller.BidRunningController`: the last plan, the profile
frozen at touch-down, the feet and one :class:`StanceRecord` per touch-down.
:func:`stance_leg_force` evaluates the frozen profile into the commanded leg force.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from math import sqrt

import numpy as np

from loco_drake.running.flight import GRAVITY
from loco_drake.running.gait_phase import STANCE

_G_VEC = np.array([0.0, 0.0, -GRAVITY])


def _flags(*values) -> np.ndarray:
    flags = np.array(values, dtype=float)
    flags.flags.writeable = False
    return flags


#: Contact flags ``[left, right]`` of a flight and of a stance on either foot: shared,
#: read-only arrays, so that an unchanged contact is the same object from tick to tick.
NO_CONTACT = _flags(0.0, 0.0)
STANCE_CONTACT = (_flags(1.0, 0.0), _flags(0.0, 1.0))


@dataclass(frozen=True)
class StanceRecord:
    """What happened at one touch-down.

    Attributes:
        index: stance index j.
        side: +1 left foot, -1 right foot.
        time: touch-down time [s].
        foothold: executed foot position [m], (3,).
        target: the target of this stance at touch-down [m], (3,).
        safeguard: True if (6.8) lowered the touch-down height of this stance.
        apex: highest CoM point of the flight before it [m] (NaN for the first).
        apex_target: the planned apex of that flight [m] (NaN for the first).
        com_state: CoM ``[x; ẋ]`` at touch-down [m, m/s], (6,).
    """

    index: int
    side: int
    time: float
    foothold: np.ndarray
    target: np.ndarray
    safeguard: bool
    apex: float
    apex_target: float
    com_state: np.ndarray


@dataclass
class RunMemory:
    """Controller state between ticks; treated as immutable (never changed in place,
    :meth:`replace` makes the next one), so Drake's state copies can share it."""

    phase: int = -1  # gait phase of the last tick (-1 before the first)
    index: int = 0  # stance index (current or upcoming) of the last tick
    plan: object = None  # the last successful BidPlan
    plan_time: float = 0.0  # [s] when it was made
    plan_index: int = 0  # stance index of its stance 0
    frozen: np.ndarray | None = None  # profile of the current stance (3, 6)
    touchdown_time: float = 0.0  # [s] of the current stance
    stance_foot: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(3))
    targets: np.ndarray | None = None  # (N, 3) of the last tick
    aim: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((2, 3)))
    feet: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((2, 3)))
    lift: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((2, 3)))
    lift_time: tuple = (0.0, 0.0)
    contact: np.ndarray = dataclasses.field(default_factory=lambda: NO_CONTACT)
    gait_timing: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(2))
    flight_max_z: float = float("nan")
    apex_target: float = float("nan")
    flight_safeguard: bool = False
    safeguard_ticks: int = 0
    failures: int = 0
    records: tuple = ()
    reference_offset: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(2))

    def __deepcopy__(self, memo):
        return self  # never mutated in place

    def replace(self, **changes) -> RunMemory:
        """A shallow copy with ``changes`` (faster than ``dataclasses.replace`` and
        ``copy.copy``: the fields are copied as one dict, no constructor runs)."""
        new = object.__new__(type(self))
        fields = new.__dict__
        fields.update(self.__dict__)
        fields.update(changes)
        return new


def stance_leg_force(memory: RunMemory, time: float, mass: float, project: bool,
                     perturbation=None) -> np.ndarray:
    """Commanded leg force [N] at ``time`` [s] of the current stance, (3,).

    ``F_ext,des = m (ẍ_plan(τ) - g_vec) - F_p`` of the frozen profile at ``τ = time - t_TD``
    (clamped to ``[0, T_s]``), (6.44)–(6.45), ``F_p`` the estimated ``perturbation`` [N]
    (None: zero); with ``project`` its component along the unit vector from the planned CoM
    to the stance foot, ``u uᵀ F`` (6.46). Zero in flight.
    """
    c = memory.frozen
    if c is None or memory.phase != STANCE:
        return np.zeros(3)
    tau = min(max(time - memory.touchdown_time, 0.0), float(memory.gait_timing[1]))
    t2 = tau * tau
    a2, a3, a4, a5 = 2.0 * mass, 6.0 * mass * tau, 12.0 * mass * t2, 20.0 * mass * t2 * tau
    # the rows' arithmetic on floats (a control tick calls this)
    rows = c.tolist()
    g = _G_VEC.tolist()
    force = [a2 * r[2] + a3 * r[3] + a4 * r[4] + a5 * r[5] - mass * g[i]
             for i, r in enumerate(rows)]
    if perturbation is not None:
        force = [force[i] - float(perturbation[i]) for i in range(3)]
    force = np.array(force)
    if not project:
        return force
    pos_row = np.array([1.0, tau, t2, t2 * tau, t2 * t2, t2 * t2 * tau])
    leg = memory.stance_foot - c @ pos_row
    length = sqrt(float(leg @ leg))
    if length < 1e-9:
        return np.zeros(3)
    u = leg / length
    return u * float(u @ force)
