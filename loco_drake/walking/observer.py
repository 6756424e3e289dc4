"""Momentum-based disturbance observer (5.68)–(5.76).

The observer integrates the known forces into an estimated momentum ``p̂`` and reads the
perturbation from the gap to the measured momentum ``m ẋ``:

    ``F̂_k = k_F (m ẋ_k - p̂_k)``                    (5.75)
    ``p̂_{k+1} = p̂_k + (F_known,k + F̂_k) Δt``       (5.76),   ``p̂_0 = m ẋ_0``.

``F_known`` is every force the controller knows of, gravity included (``F_ext + m g_vec``).
For a constant perturbation the estimate follows a first-order lag of time constant
``1/k_F`` (5.70): with the exact momentum update of a zero-order-hold force,
``F̂_k = F_p (1 - (1 - k_F Δt)^k)``.

The output is clamped to ``‖F̂‖ ≤ force_limit``.  The momentum estimate integrates the
unclamped estimate, so the internal state keeps tracking the true perturbation while the
output saturates (no wind-up when the perturbation ends).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array, check_positive

#: A zero known force (three floats).
_NO_FORCE = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class DisturbanceObserverParams:
    """Parameters of the disturbance observer.

    Attributes:
        mass: modelled mass [kg], > 0.
        k_F: observer bandwidth [1/s], > 0; the estimate lags by ``1/k_F``.
        dt: sampling time [s], > 0, with ``k_F dt ≤ 1`` (larger values oscillate).
        force_limit: bound on ``‖F̂‖`` [N], > 0 (``inf`` for no bound).
    """

    mass: float
    k_F: float
    dt: float
    force_limit: float = math.inf

    def __post_init__(self):
        for name in ("mass", "k_F", "dt"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        limit = self.force_limit
        if not (isinstance(limit, (int, float)) and limit > 0 and not math.isnan(limit)):
            raise ConfigError(f"force_limit={limit!r} must be > 0 (inf for no bound)")
        object.__setattr__(self, "force_limit", float(limit))
        if self.k_F * self.dt > 1.0:
            raise ConfigError(
                f"k_F*dt={self.k_F * self.dt!r} must be <= 1 (k_F={self.k_F!r}, dt={self.dt!r})"
            )

    @property
    def time_constant(self) -> float:
        """Lag ``1/k_F`` [s] of the estimate."""
        return 1.0 / self.k_F


class DisturbanceObserver:
    """Pure discrete observer; the state ``p̂`` (3,) [kg m/s] is held by the caller."""

    def __init__(self, params: DisturbanceObserverParams):
        if not isinstance(params, DisturbanceObserverParams):
            raise ConfigError(f"params={params!r} is not a DisturbanceObserverParams")
        self.params = params

    def initial_state(self, xd0) -> np.ndarray:
        """``p̂_0 = m ẋ_0`` [kg m/s] from the initial CoM velocity [m/s]."""
        return self.params.mass * as_finite_array("xd0", xd0, (3,))

    def _raw(self, p_hat, xd) -> np.ndarray:
        p = self.params
        return p.k_F * (p.mass * np.asarray(xd, dtype=float) - np.asarray(p_hat, dtype=float))

    def _clamp(self, f: np.ndarray) -> np.ndarray:
        limit = self.params.force_limit
        norm = math.sqrt(float(f @ f))
        return f * (limit / norm) if norm > limit else f

    def estimate(self, p_hat, xd) -> np.ndarray:
        """Perturbation estimate ``F̂`` [N] (5.75), clamped to ``force_limit``."""
        return self._clamp(self._raw(p_hat, xd))

    def update(self, p_hat, xd, f_known) -> tuple[np.ndarray, np.ndarray]:
        """One tick: ``(p̂_{k+1}, F̂_k)`` from ``p̂_k``, ``ẋ_k`` [m/s] and ``F_known,k`` [N].

        (5.75)–(5.76); ``F_known`` includes gravity.  ``F̂_k`` is clamped, ``p̂`` integrates
        the unclamped value (see the module docstring).
        """
        p_next, f_hat = self.step(np.asarray(p_hat, dtype=float).tolist(),
                                  np.asarray(xd, dtype=float).tolist(),
                                  np.asarray(f_known, dtype=float).tolist())
        return np.array(p_next), np.array(f_hat)

    def step(self, p_hat, xd, f_known) -> tuple[list, list]:
        """:meth:`update` over three-float sequences, returning two lists of floats.

        The same arithmetic as the array form, element by element: a control tick calls
        this, and plain floats skip numpy's per-call overhead on (3,) arrays.
        """
        p = self.params
        k_F, mass, dt = p.k_F, p.mass, p.dt
        raw = [k_F * (mass * xd[i] - p_hat[i]) for i in range(3)]
        p_next = [p_hat[i] + (f_known[i] + raw[i]) * dt for i in range(3)]
        norm = math.sqrt(raw[0] * raw[0] + raw[1] * raw[1] + raw[2] * raw[2])
        if norm > p.force_limit:
            scale = p.force_limit / norm
            return p_next, [raw[i] * scale for i in range(3)]
        return p_next, raw

    def step_measured(self, prediction, xd, f_known_last) -> tuple[list, list]:
        """One tick when the known force is *measured*: ``F_known`` [N] (gravity included)
        is the force that acted over the interval that just ended, as a simulator's or a
        robot's contact force sensing reports it after the step.

        (5.76) is then completed one tick later, when that force is known: with the
        ``prediction = p̂_{k-1} + F̂_{k-1} Δt`` [kg m/s] held by the caller,

            ``p̂_k = prediction + F_known,k-1 Δt``,   ``F̂_k = k_F (m ẋ_k - p̂_k)``  (5.75),

        and the next prediction is ``p̂_k + F̂_k Δt``.  Integrating the measured force in
        the interval it acted in keeps impacts (a large contact force during one step) out
        of the estimate; :meth:`step` would add it one interval late.  Returns
        ``(next prediction, F̂_k clamped)`` as lists of floats.
        """
        dt = self.params.dt
        p_hat = [prediction[i] + f_known_last[i] * dt for i in range(3)]
        # (5.75) and the next prediction: :meth:`step` with no known force still to come.
        return self.step(p_hat, xd, _NO_FORCE)
