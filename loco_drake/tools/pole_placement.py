"""Pole placement for error dynamics of order n (3.5)-(3.7).

The closed loop is ``e^(n) = [k1 … kn]·[e, ė, …, e^(n-1)]``: the companion matrix ``A``
of (3.5) has ones on its super-diagonal and the gains in its last row.  Its
characteristic polynomial ``λⁿ - kn λⁿ⁻¹ - … - k1`` (3.6) equals ``Π (λ - λi)`` (3.7), so

* 1st order: ``k1 = λ1``
* 2nd order: ``k1 = -λ1λ2``, ``k2 = λ1 + λ2``
* 3rd order: ``k1 = λ1λ2λ3``, ``k2 = -(λ1λ2 + λ1λ3 + λ2λ3)``, ``k3 = λ1 + λ2 + λ3``

With this sign convention the gains of a stable loop are negative (for real
eigenvalues): e.g. a PD loop is ``ë = k1 e + k2 ė`` with ``k1, k2 < 0``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from loco_drake.errors import ConfigError

#: Relative tolerance for matching complex-conjugate eigenvalue pairs.
_CONJUGATE_TOL = 1e-9


def _check_eigenvalues(eigenvalues) -> np.ndarray:
    """Validate requested eigenvalues: finite, conjugate-closed, strictly stable."""
    try:
        lam = np.atleast_1d(np.asarray(eigenvalues, dtype=complex))
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"eigenvalues={eigenvalues!r} are not numeric") from exc
    if lam.ndim != 1 or lam.size == 0:
        raise ConfigError(f"eigenvalues={eigenvalues!r} must be a non-empty 1-D sequence")
    if not np.all(np.isfinite(lam)):
        raise ConfigError(f"eigenvalues={eigenvalues!r} contain NaN or inf")
    unstable = lam.real >= 0.0
    if np.any(unstable):
        raise ConfigError(
            f"eigenvalues={eigenvalues!r}: {lam[unstable].tolist()} have real part >= 0 "
            "(the error dynamics would not converge)"
        )
    _check_conjugates(lam, eigenvalues)
    return lam


def _check_conjugates(lam: np.ndarray, original) -> None:
    scale = max(1.0, float(np.abs(lam).max()))
    unmatched = list(lam[np.abs(lam.imag) > _CONJUGATE_TOL * scale])
    while unmatched:
        z = unmatched.pop()
        partner = [abs(w - np.conj(z)) for w in unmatched]
        if not partner or min(partner) > _CONJUGATE_TOL * scale:
            raise ConfigError(
                f"eigenvalues={original!r}: {z!r} has no complex-conjugate partner "
                "(the gains would be complex)"
            )
        unmatched.pop(int(np.argmin(partner)))


def gains_from_eigenvalues(eigenvalues) -> np.ndarray:
    """Gains ``[k1 … kn]`` placing the eigenvalues of the companion matrix (3.5) at ``λi``.

    Works for any order ``n = len(eigenvalues)``; orders 1-3 reproduce the table of
    Sec. 3.2.  Complex eigenvalues must come in conjugate pairs.

    Args:
        eigenvalues: Requested closed-loop eigenvalues [1/s], all with negative real part.

    Returns:
        Real gains ``(n,)``; gain ``k_j`` multiplies ``e^(j-1)``.

    Raises:
        ConfigError: an eigenvalue with real part >= 0 or without conjugate partner.
    """
    lam = _check_eigenvalues(eigenvalues)
    # np.poly: λⁿ + c1 λⁿ⁻¹ + … + cn; matching λⁿ - kn λⁿ⁻¹ - … - k1 gives k_j = -c_{n-j+1}.
    coeffs = np.poly(lam)
    return -np.real(coeffs[1:][::-1]).astype(float)


def companion_matrix(gains) -> np.ndarray:
    """Closed-loop matrix ``A`` of (3.5) for gains ``[k1 … kn]``: shape ``(n, n)``."""
    k = np.atleast_1d(np.asarray(gains, dtype=float))
    if k.ndim != 1 or k.size == 0 or not np.all(np.isfinite(k)):
        raise ConfigError(f"gains={gains!r} must be a non-empty finite 1-D sequence")
    n = k.size
    a = np.zeros((n, n))
    a[:-1, 1:] = np.eye(n - 1)
    a[-1] = k
    return a


def eigenvalues_from_gains(gains) -> np.ndarray:
    """Inverse check: the roots of the characteristic polynomial (3.6) of gains ``[k1 … kn]``.

    Returns:
        The ``n`` closed-loop eigenvalues (complex array), sorted by real then imaginary part.
    """
    k = companion_matrix(gains)[-1]
    # λⁿ - kn λⁿ⁻¹ - … - k1 in descending powers.
    roots = np.roots(np.concatenate(([1.0], -k[::-1])))
    return np.sort_complex(roots.astype(complex))


def first_order_gain(lambda1: float) -> float:
    """``k1 = λ1`` for ``ė = k1 e`` (table of Sec. 3.2)."""
    return float(gains_from_eigenvalues([lambda1])[0])


def second_order_gains(lambda1: complex, lambda2: complex) -> tuple[float, float]:
    """``(k1, k2) = (-λ1λ2, λ1 + λ2)`` for ``ë = k1 e + k2 ė`` (table of Sec. 3.2)."""
    k1, k2 = gains_from_eigenvalues([lambda1, lambda2])
    return float(k1), float(k2)


def third_order_gains(
    lambda1: complex, lambda2: complex, lambda3: complex
) -> tuple[float, float, float]:
    """``(k1, k2, k3)`` for ``e⃛ = k1 e + k2 ė + k3 ë`` (table of Sec. 3.2)."""
    k1, k2, k3 = gains_from_eigenvalues([lambda1, lambda2, lambda3])
    return float(k1), float(k2), float(k3)


@dataclass(frozen=True)
class PidGains:
    """PID gains for a second-order plant, in the sign convention of (3.5).

    The loop is ``ë = integral ∫e dt + proportional e + derivative ė``; for a stable
    placement with real eigenvalues all three gains are negative.

    Attributes:
        integral: Gain on ``∫e dt`` [1/s³].
        proportional: Gain on ``e`` [1/s²].
        derivative: Gain on ``ė`` [1/s].
    """

    integral: float
    proportional: float
    derivative: float

    def acceleration(self, error_integral, error, error_rate):
        """Commanded error acceleration ``ë`` (vectorised over the error arrays)."""
        return (
            self.integral * np.asarray(error_integral)
            + self.proportional * np.asarray(error)
            + self.derivative * np.asarray(error_rate)
        )


def pid_gains(lambda1: complex, lambda2: complex, lambda3: complex) -> PidGains:
    """PID gains from the third-order placement: integral ``k1``, proportional ``k2``,
    derivative ``k3`` (Sec. 3.2, error integral as additional state)."""
    k1, k2, k3 = third_order_gains(lambda1, lambda2, lambda3)
    return PidGains(integral=k1, proportional=k2, derivative=k3)
