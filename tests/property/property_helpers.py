"""Shared hypothesis settings, strategies and checks of the property tests (imported as a
top-level module)."""

import math
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from loco_drake.errors import ConfigError

#: Reproducible, time-bounded examples: the same inputs on every run, no deadline (the
#: first call of a planner may compile or fill caches), no example database on disk.
PROPERTY = settings(
    derandomize=True,
    deadline=None,
    max_examples=60,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)

#: Values that are not a finite number: NaN, infinities and wrong types.
NON_FINITE = st.sampled_from([math.nan, math.inf, -math.inf])
WRONG_TYPES = st.sampled_from([None, "abc", "", [1.0, 2.0], {"a": 1.0}, (), object()])
BAD_SCALARS = st.one_of(NON_FINITE, WRONG_TYPES)


def finite(lo: float, hi: float) -> st.SearchStrategy:
    """Finite floats in ``[lo, hi]``."""
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def vectors(n: int, lo: float = -2.0, hi: float = 2.0) -> st.SearchStrategy:
    """``(n,)`` float arrays with entries in ``[lo, hi]``."""
    return st.lists(finite(lo, hi), min_size=n, max_size=n).map(np.array)


def bad_arrays(shape: tuple) -> st.SearchStrategy:
    """Invalid stand-ins for a float array of ``shape``: a NaN/inf entry, a wrong shape, a
    string entry, or a wrong type altogether."""
    size = int(np.prod(shape)) if shape else 1

    def poisoned(args):
        value, index = args
        arr = np.zeros(shape, dtype=float)
        arr.flat[index % size] = value
        return arr

    wrong_shapes = [s for s in ((), (1,), (2, 2), (size + 1,), (*shape, 1), (0, 3)) if s != shape]
    strings = np.zeros(shape, dtype=object)
    strings.flat[0] = "abc"
    return st.one_of(
        st.tuples(NON_FINITE, st.integers(0, size - 1)).map(poisoned),
        st.sampled_from(wrong_shapes).map(np.ones),
        st.just(strings.tolist() if shape else "abc"),
        st.sampled_from([None, "abc", "", {"a": 1.0}, object(), [1.0] * (size + 1)]),
    )


def assert_config_error(fn, field: str, *args, **kwargs) -> str:
    """Call ``fn``; it must raise :class:`ConfigError` (nothing else, and not return) with a
    one-line message naming ``field`` (as a word).  Returns the message."""
    try:
        result = fn(*args, **kwargs)
    except ConfigError as exc:
        message = str(exc)
    except Exception as exc:  # noqa: BLE001 - the property is "no other exception type"
        pytest.fail(f"{fn.__name__} raised {type(exc).__name__}: {exc} (expected ConfigError "
                    f"naming {field!r})")
    else:
        pytest.fail(f"{fn.__name__} accepted invalid {field!r} and returned {result!r:.200}")
    assert "\n" not in message, message
    assert re.search(rf"(?<![A-Za-z0-9_]){re.escape(field)}(?![A-Za-z0-9_])", message), (
        f"message does not name {field!r}: {message}")
    return message
