"""Boundary-value polynomials (3.1)-(3.4) and the quintic point-to-point blend.

A polynomial of order ``n`` is ``f(t) = t(t)ᵀ p`` with the time row
``t(t) = [1, t, …, tⁿ]`` (3.1); its ``d``-th derivative is ``t^(d)(t)ᵀ p`` (3.2).
Stacking one row per boundary condition gives ``T_c p = f_c`` (3.3), solved for ``p``
(3.4).  Values may be vectors, so one solve yields e.g. x, y and z together: the
coefficients then have shape ``(n + 1, dim)``.

The same solver serves swing-foot profiles (4.14), eCMP transitions (5.34) and BID stance
profiles (6.2).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from functools import lru_cache

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array, check_positive, short_repr

#: Largest accepted condition number of the column-equilibrated condition matrix.
MAX_CONDITION = 1e12

#: Coefficients of ``φ(τ) = 10τ³ - 15τ⁴ + 6τ⁵`` in ascending powers (5.34).
QUINTIC_BLEND_COEFFS = np.array([0.0, 0.0, 0.0, 10.0, -15.0, 6.0])


@lru_cache(maxsize=256)
def _derivative_tables(order: int, max_derivative: int) -> tuple[np.ndarray, np.ndarray]:
    """Falling-factorial factors ``C[d, i] = i!/(i-d)!`` and exponents ``E[d, i] = i - d``.

    Entries with ``i < d`` have ``C = 0`` and ``E = 0``.  The arrays are read-only.
    """
    i = np.arange(order + 1)
    factors = np.zeros((max_derivative + 1, order + 1))
    factors[0] = 1.0
    for d in range(1, max_derivative + 1):
        factors[d] = factors[d - 1] * np.maximum(i - d + 1, 0)
    exponents = np.maximum(i[None, :] - np.arange(max_derivative + 1)[:, None], 0).astype(float)
    factors.flags.writeable = False
    exponents.flags.writeable = False
    return factors, exponents


def _check_order(order: int) -> int:
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 0:
        raise ConfigError(f"order={order!r} must be an integer >= 0")
    return int(order)


def _check_derivative(derivative) -> int:
    if isinstance(derivative, bool) or not isinstance(derivative, (int, np.integer)):
        raise ConfigError(f"derivative={derivative!r} must be an integer >= 0")
    if derivative < 0:
        raise ConfigError(f"derivative={derivative!r} must be an integer >= 0")
    return int(derivative)


def time_row(t: float, order: int, derivative: int = 0) -> np.ndarray:
    """Row ``t^(d)(t) = d^d/dt^d [1, t, …, tⁿ]`` of (3.2).

    Args:
        t: Evaluation time [s].
        order: Polynomial order ``n`` (``n + 1`` coefficients).
        derivative: Derivative order ``d`` >= 0.

    Returns:
        Array of shape ``(order + 1,)``.
    """
    order = _check_order(order)
    d = _check_derivative(derivative)
    t = float(as_finite_array("t", t, ()))
    factors, exponents = _derivative_tables(order, d)
    return factors[d] * t ** exponents[d]


def condition_matrix(times, derivatives, order: int) -> np.ndarray:
    """Stack the rows ``t^(d_i)(t_i)ᵀ`` into ``T_c`` of (3.3); shape ``(len(times), order+1)``."""
    order = _check_order(order)
    times = as_finite_array("times", times, (None,))
    derivatives = np.asarray(derivatives)
    integral = np.issubdtype(derivatives.dtype, np.integer)
    if derivatives.shape not in ((), times.shape) or (
        derivatives.size and (not integral or derivatives.min() < 0)
    ):
        raise ConfigError(
            f"derivatives={short_repr(derivatives.tolist())} must be {times.size} integers >= 0"
        )
    max_d = int(derivatives.max()) if derivatives.size else 0
    factors, exponents = _derivative_tables(order, max_d)
    return factors[derivatives] * times[:, None] ** exponents[derivatives]


def solve_polynomial(conditions: Sequence[tuple], order: int) -> np.ndarray:
    """Solve the boundary-value problem (3.3)-(3.4) for the polynomial coefficients.

    Use segment-local time (e.g. ``t = 0`` at the segment start): the monomial basis at
    large time offsets is genuinely ill-conditioned and is rejected.

    Args:
        conditions: ``order + 1`` tuples ``(t [s], derivative, value)``; every ``value``
            is a scalar or a vector of one common length ``dim``.
        order: Polynomial order ``n``.

    Returns:
        Coefficients ``p`` in ascending powers, shape ``(n + 1,)`` for scalar values or
        ``(n + 1, dim)`` for vector values.

    Raises:
        ConfigError: wrong number of conditions, non-finite values, mismatched value
            shapes, or a singular / ill-conditioned condition matrix (e.g. two identical
            conditions, or more derivative conditions than the order supports).
    """
    order = _check_order(order)
    try:
        len(conditions)
    except TypeError as exc:
        raise ConfigError(
            f"conditions={short_repr(conditions)} must be a list of (t, derivative, value)"
        ) from exc
    if len(conditions) != order + 1:
        raise ConfigError(
            f"len(conditions)={len(conditions)} must equal order + 1 = {order + 1}"
        )
    try:
        times = np.array([c[0] for c in conditions], dtype=float)
        derivatives = [c[1] for c in conditions]
        rhs = np.array([c[2] for c in conditions], dtype=float)
    except (TypeError, ValueError, IndexError) as exc:
        raise ConfigError(
            f"conditions={short_repr(conditions)} must be (t, derivative, value) tuples "
            "with values of one common shape"
        ) from exc
    for d in derivatives:
        _check_derivative(d)
    if times.ndim != 1:
        raise ConfigError(f"condition times have shape {times.shape[1:]}, expected scalars")
    if rhs.ndim > 2:
        raise ConfigError(f"condition values have shape {rhs.shape[1:]}, expected scalar or vector")
    if not (np.isfinite(times.sum()) and np.isfinite(rhs.sum())):
        raise ConfigError(f"conditions={short_repr(conditions)} contain NaN or inf")
    factors, exponents = _derivative_tables(order, max(derivatives))
    matrix = factors[derivatives] * times[:, None] ** exponents[derivatives]
    return _solve(matrix, rhs, conditions)


def _solve(matrix: np.ndarray, rhs: np.ndarray, conditions) -> np.ndarray:
    # Column equilibration makes the conditioning test independent of the time unit.
    scale = np.abs(matrix).max(axis=0)
    if not scale.all():
        raise ConfigError(
            f"conditions={_describe(conditions)} leave coefficient(s) "
            f"{np.flatnonzero(scale == 0.0).tolist()} undetermined"
        )
    scaled = matrix / scale
    try:
        inverse = np.linalg.inv(scaled)
    except np.linalg.LinAlgError as exc:
        raise ConfigError(f"conditions={_describe(conditions)} give a singular system") from exc
    # 1-norm condition estimate: every column of ``scaled`` has entries <= 1, so
    # ||scaled||_1 <= n + 1.
    cond = len(scale) * np.abs(inverse).sum(axis=0).max()
    if not cond <= MAX_CONDITION:
        raise ConfigError(
            f"conditions={_describe(conditions)} give an ill-conditioned system "
            f"(condition number ~{cond:.3g} > {MAX_CONDITION:.0e}): conditions too close together, "
            "or use segment-local time"
        )
    solution = inverse @ rhs
    return solution / (scale if rhs.ndim == 1 else scale[:, None])


def _describe(conditions) -> str:
    return repr([(float(t), int(d)) for t, d, _ in conditions])


def polyval(coeffs, t, derivative: int = 0) -> np.ndarray | float:
    """Evaluate the ``d``-th derivative of ``t(t)ᵀ p`` (3.2), vectorised over ``t``.

    Args:
        coeffs: Coefficients ``(n + 1,)`` or ``(n + 1, dim)`` in ascending powers.
        t: Scalar time [s] or array of times ``(k,)``.
        derivative: Derivative order ``d`` >= 0 (above ``n`` the result is zero).

    Returns:
        For scalar ``t``: a float or ``(dim,)``; for ``(k,)`` times: ``(k,)`` or ``(k, dim)``.

    Raises:
        ConfigError: coefficients that are not an ``(n + 1,)`` / ``(n + 1, dim)`` array of
            numbers, a time that is not a number, or a non-finite result (NaN/inf in the
            coefficients or times, or an overflow).
    """
    return _evaluate(coeffs, t, derivative, "t")


def _evaluate(coeffs, t, derivative, t_name: str):
    """:func:`polyval`; ``t_name`` names the time argument in error messages."""
    try:
        coeffs = np.asarray(coeffs, dtype=float)
        t_arr = np.asarray(t, dtype=float)
    except (TypeError, ValueError) as exc:
        _check_numbers(coeffs, t, t_name)
        raise ConfigError(f"{t_name}={short_repr(t)} is not a number") from exc
    if coeffs.ndim not in (1, 2) or coeffs.shape[0] == 0:
        raise ConfigError(f"coeffs has shape {coeffs.shape}, expected (n+1,) or (n+1, dim)")
    if np.isnan(t_arr).any():  # (NaN⁰ = 1: a constant would hide it)
        raise ConfigError(f"{t_name}={short_repr(t)} contains NaN")
    d = _check_derivative(derivative)
    order = coeffs.shape[0] - 1
    factors, exponents = _derivative_tables(order, d)
    rows = factors[d] * t_arr[..., None] ** exponents[d]
    out = rows @ coeffs
    if not np.isfinite(out).all():
        as_finite_array("coeffs", coeffs)
        as_finite_array(t_name, t_arr)
        raise ConfigError(f"{t_name}={short_repr(t)} is too large: the polynomial overflows")
    return float(out) if out.ndim == 0 else out


def _check_numbers(coeffs, t, t_name: str) -> None:
    as_finite_array("coeffs", coeffs)
    as_finite_array(t_name, t)


class Polynomial:
    """A (vector-valued) polynomial ``f(t) = t(t)ᵀ p`` (3.1).

    Args:
        coeffs: Coefficients ``(n + 1,)`` or ``(n + 1, dim)`` in ascending powers.
    """

    __slots__ = ("coeffs",)

    def __init__(self, coeffs) -> None:
        coeffs = as_finite_array("coeffs", coeffs)
        if coeffs.ndim not in (1, 2) or coeffs.shape[0] == 0:
            raise ConfigError(f"coeffs has shape {coeffs.shape}, expected (n+1,) or (n+1, dim)")
        self.coeffs = coeffs

    @classmethod
    def from_conditions(cls, conditions: Sequence[tuple], order: int) -> Polynomial:
        """Build from conditions ``(t, derivative, value)``; see :func:`solve_polynomial`."""
        return cls(solve_polynomial(conditions, order))

    @property
    def order(self) -> int:
        """Polynomial order ``n``."""
        return self.coeffs.shape[0] - 1

    def __call__(self, t, derivative: int = 0):
        """Value of the ``derivative``-th time derivative at ``t`` (scalar or array)."""
        return polyval(self.coeffs, t, derivative)

    def __repr__(self) -> str:
        return f"Polynomial(order={self.order}, coeffs={self.coeffs.tolist()!r})"


def quintic_blend(tau, derivative: int = 0):
    """``d^k φ/dτ^k`` of the blend ``φ(τ) = 10τ³ - 15τ⁴ + 6τ⁵`` (5.34).

    ``φ(0) = 0``, ``φ(1) = 1`` and the first two derivatives vanish at both ends.
    ``tau`` is not clipped: callers that need a held end value clip it to ``[0, 1]``.
    """
    return _evaluate(QUINTIC_BLEND_COEFFS, tau, derivative, "tau")


def quintic_blend_time(t, duration: float, derivative: int = 0):
    """Time derivative ``d^k/dt^k φ(t/T) = T^-k φ^(k)(t/T)`` of a blend of length ``T`` [s]."""
    check_positive("duration", duration)
    tau = as_finite_array("t", t) / duration
    return quintic_blend(tau, derivative) / duration**derivative


def stack_conditions(
    times: Iterable[float], derivatives: Iterable[int], values: Iterable
) -> list[tuple]:
    """Zip parallel sequences into ``(t, derivative, value)`` tuples (:func:`solve_polynomial`)."""
    return list(zip(times, derivatives, values))
