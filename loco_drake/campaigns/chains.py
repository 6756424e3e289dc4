"""Chains of cases: a grid case alone, or the trials of one boundary search.

A :class:`Chain` hands out its next case once it knows whether the previous one was
survived, so the executor can run many chains in parallel: every grid case is a chain of
one, every (direction, phase, duration) of a bisection is a chain following
:func:`~loco_drake.experiments.search.boundary_trials`, the rule of
:func:`~loco_drake.experiments.search.bisect_boundary` one trial at a time. A trial
recorded with an error counts as not survived.
"""

from __future__ import annotations

import math
from collections.abc import Generator

from loco_drake.campaigns.cases import make_case
from loco_drake.experiments.search import SearchResult, boundary_trials

#: Name of the searched value in the :class:`SearchResult` of a chain.
PARAMETER = "push_force_n"


def expected_trials(low: float, high: float, tolerance: float, check_low: bool) -> int:
    """Trials of :func:`~loco_drake.experiments.search.boundary_trials` when the boundary
    lies between ``low`` and ``high`` (progress estimate; more when ``high`` is doubled)."""
    halvings = max(0, math.ceil(math.log2((high - low) / tolerance)))
    return int(check_low) + 1 + halvings


def _single(value: float) -> Generator[float, bool, None]:
    yield value


class Chain:
    """Cases of one (direction, phase, duration) handed out one after the other.

    Args:
        context: the campaign's :class:`~.cases.CampaignContext`.
        angle_deg, phase, push_start_s, push_duration_s: the push of every case.
        values: generator of forces [N] that is sent the survival of each.
        expected: cases expected (progress).
    """

    def __init__(self, context, angle_deg: float, phase: float, push_start_s: float,
                 push_duration_s: float, values: Generator, expected: int = 1) -> None:
        self.context = context
        self.key = (float(angle_deg), float(phase), float(push_duration_s))
        self.push_start_s = float(push_start_s)
        self.cases: list = []
        self.result: SearchResult | None = None
        self.finished = False
        self._values = values
        self._expected = expected

    def next_case(self, survived: bool | None = None):
        """The next case, given whether the previous one (None for the first) was
        survived; None when the chain is finished."""
        try:
            force = next(self._values) if not self.cases else self._values.send(survived)
        except StopIteration as stop:
            self.result, self.finished = stop.value, True
            return None
        angle, phase, duration = self.key
        case = make_case(self.context, angle, force, phase, self.push_start_s, duration)
        self.cases.append(case)
        return case

    def expected(self) -> int:
        """Cases this chain is expected to take in all."""
        return len(self.cases) if self.finished else max(self._expected, len(self.cases))


def grid_chains(spec, context, starts: dict[float, float]) -> list[Chain]:
    """One chain of one case per (direction, magnitude, phase, duration), ordered by
    phase, duration, magnitude, direction."""
    return [Chain(context, angle, phase, starts[phase], duration, _single(float(force)))
            for phase in spec.phases for duration in spec.durations
            for force in spec.magnitudes for angle in spec.angle_list()]


def bisection_chains(spec, context, starts: dict[float, float]) -> list[Chain]:
    """One :func:`~loco_drake.experiments.search.boundary_trials` chain per (direction,
    phase, duration)."""
    search = spec.search
    expected = expected_trials(search.low, search.high, search.tolerance, search.check_low)
    return [Chain(context, angle, phase, starts[phase], duration,
                  boundary_trials(PARAMETER, search.low, search.high, search.tolerance,
                                  search.max_value, search.check_low), expected)
            for phase in spec.phases for duration in spec.durations
            for angle in spec.angle_list()]


def make_chains(spec, context, starts: dict[float, float]) -> list[Chain]:
    """The chains of ``spec``'s mode."""
    return (grid_chains if spec.mode == "grid" else bisection_chains)(spec, context, starts)
