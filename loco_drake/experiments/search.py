"""One search for the boundary of what an experiment survives, with one result shape.

:func:`bisect_boundary` brackets and bisects a scalar (a push force, a permanent force)
between a survived and a failed value; push searches of every experiment return its
:class:`SearchResult`.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from dataclasses import dataclass, field

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import check_nonnegative, check_positive


@dataclass
class Trial:
    """One simulation of the search: the ``value`` tried and whether it was survived."""

    value: float
    survived: bool


@dataclass
class SearchResult:
    """The boundary found by :func:`bisect_boundary`.

    Attributes:
        parameter: what was searched, with its unit (e.g. ``"push_force_n"``).
        survived: largest value survived (None: not even ``low``).
        failed: smallest value failed (None: even ``max_value`` was survived).
        trials: every simulation in the order run.
    """

    parameter: str
    survived: float | None
    failed: float | None
    trials: list[Trial] = field(default_factory=list)

    def as_dict(self) -> dict:
        """JSON-able form (for metrics)."""
        return {"parameter": self.parameter, "survived": self.survived, "failed": self.failed,
                "trials": [[t.value, t.survived] for t in self.trials]}


def boundary_trials(parameter: str, low: float, high: float, tolerance: float,
                    max_value: float | None = None, check_low: bool = True
                    ) -> Generator[float, bool, SearchResult]:
    """The boundary search one trial at a time: a generator that yields each value to try,
    is sent whether it was survived, and returns the :class:`SearchResult` (its
    ``StopIteration.value``). Campaigns run many of them side by side; the rule is
    :func:`bisect_boundary`'s (arguments as there, checked at the first ``next``)."""
    check_nonnegative("low", low)
    check_positive("tolerance", tolerance)
    if not high > low:
        raise ConfigError(f"high={high!r} must be > low={low!r}")
    if max_value is not None and max_value < high:
        raise ConfigError(f"max_value={max_value!r} must be >= high={high!r}")
    result = SearchResult(parameter, None, None)

    def record(value: float, survived) -> bool:
        result.trials.append(Trial(float(value), bool(survived)))
        return bool(survived)

    if check_low and not record(low, (yield float(low))):
        result.failed = float(low)
        return result
    while record(high, (yield float(high))):
        if max_value is not None and high >= max_value:
            result.survived = float(high)
            return result
        low = high
        high = 2.0 * high if max_value is None else min(2.0 * high, max_value)
    while high - low > tolerance:
        mid = 0.5 * (low + high)
        if record(mid, (yield mid)):
            low = mid
        else:
            high = mid
    result.survived, result.failed = float(low), float(high)
    return result


def bisect_boundary(survives: Callable[[float], bool], parameter: str, low: float,
                    high: float, tolerance: float, max_value: float | None = None,
                    check_low: bool = True) -> SearchResult:
    """Bracket, then bisect, the largest value ``survives`` accepts.

    ``high`` is doubled (up to ``max_value``) while it is survived, so the boundary is
    bracketed; then the bracket is halved until it is narrower than ``tolerance``.

    Args:
        survives: one simulation: True if the value is survived.
        parameter: name of the value (with its unit) for the result.
        low: a value expected to be survived (tried first with ``check_low``).
        high: first upper guess (> low).
        tolerance: stop when ``failed - survived`` is below it (> 0).
        max_value: stop doubling here (None: no bound).
        check_low: try ``low`` first; if it fails the result has ``survived=None``.
    """
    trials = boundary_trials(parameter, low, high, tolerance, max_value, check_low)
    value = next(trials)
    try:
        while True:
            value = trials.send(bool(survives(float(value))))
    except StopIteration as stop:
        return stop.value
