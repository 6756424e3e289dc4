"""Input validation helpers: each raises :class:`~loco_drake.errors.ConfigError` naming
the field and the offending value."""

from __future__ import annotations

import numpy as np

from loco_drake.errors import ConfigError


def as_finite_array(name: str, value, shape: tuple | None = None) -> np.ndarray:
    """Return ``value`` as a float array, rejecting NaN/inf and (optionally) a wrong shape.

    ``shape`` may contain ``None`` for a free dimension, e.g. ``(None, 3)``.
    """
    if value is None:  # np.asarray(None, dtype=float) would be NaN
        raise ConfigError(f"{name}=None is not numeric")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{name}={short_repr(value)} is not numeric") from exc
    if shape is not None and arr.shape != shape:
        ok = arr.ndim == len(shape) and all(
            s is None or s == a for s, a in zip(shape, arr.shape)
        )
        if not ok:
            raise ConfigError(f"{name} has shape {arr.shape}, expected {shape}")
    if not np.isfinite(arr).all():
        raise ConfigError(f"{name}={_short(arr)} contains NaN or inf")
    return arr


def check_positive(name: str, value: float) -> float:
    """Return ``value`` as float if it is a finite number (not a bool or a string) > 0."""
    v = _finite_scalar(name, value)
    if not v > 0.0:
        raise ConfigError(f"{name}={value!r} must be > 0")
    return v


def check_nonnegative(name: str, value: float) -> float:
    """Return ``value`` as float if it is a finite number (not a bool or a string) >= 0."""
    v = _finite_scalar(name, value)
    if v < 0.0:
        raise ConfigError(f"{name}={value!r} must be >= 0")
    return v


def check_choice(name: str, value, choices) -> None:
    """Raise unless ``value`` is one of ``choices``."""
    if value not in choices:
        raise ConfigError(f"{name}={value!r} is not one of {sorted(choices)}")


def check_fraction(name: str, value) -> float:
    """Raise :class:`ConfigError` unless ``value`` is a number (int or float) in [0, 1]."""
    if not (isinstance(value, (int, float)) and 0.0 <= value <= 1.0):  # NaN fails too
        raise ConfigError(f"{name}={value!r} must be a number in [0, 1]")
    return float(value)


def _finite_scalar(name: str, value) -> float:
    if isinstance(value, (bool, np.bool_, str, bytes)):  # float() would accept these
        raise ConfigError(f"{name}={value!r} is not a number")
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{name}={value!r} is not a number") from exc
    if not np.isfinite(v):
        raise ConfigError(f"{name}={value!r} must be finite")
    return v


def short_repr(value, limit: int = 120) -> str:
    """``repr(value)`` on one line and at most ``limit`` characters, for error messages
    (arrays are printed compactly)."""
    if isinstance(value, np.ndarray):
        return _short(value)
    text = " ".join(repr(value).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _short(arr: np.ndarray) -> str:
    """``arr`` printed on one line (error messages are single lines), at most 120 chars."""
    text = "".join(np.array2string(arr, precision=4, threshold=12).splitlines())
    return text if len(text) < 120 else text[:117] + "..."
