"""The shared boundary search: bracketing, bisection, bounds and one result shape."""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from loco_drake.errors import ConfigError
from loco_drake.experiments.search import bisect_boundary, boundary_trials


@pytest.mark.parametrize("boundary", [37.0, 150.0, 999.0])
def test_bisection_brackets_the_boundary_within_tolerance(boundary):
    """For a survival rule ``value <= boundary`` the result brackets the boundary, the
    bracket is narrower than the tolerance, and every trial is recorded in order."""
    found = bisect_boundary(lambda v: v <= boundary, "force_n", 0.0, 100.0, 2.0)
    assert found.survived <= boundary < found.failed
    assert found.failed - found.survived <= 2.0
    assert [t.survived for t in found.trials] == [t.value <= boundary for t in found.trials]
    assert found.as_dict()["trials"][0] == [0.0, True]


def test_low_failing_and_max_survived_are_reported():
    """A failing ``low`` gives survived=None; a survived ``max_value`` gives failed=None."""
    none = bisect_boundary(lambda v: False, "force_n", 10.0, 100.0, 1.0)
    assert none.survived is None and none.failed == 10.0 and len(none.trials) == 1
    strong = bisect_boundary(lambda v: True, "force_n", 0.0, 100.0, 1.0, max_value=400.0)
    assert strong.survived == 400.0 and strong.failed is None
    assert [t.value for t in strong.trials] == [0.0, 100.0, 200.0, 400.0]


def test_without_low_check_the_first_trial_is_high():
    """``check_low=False`` starts at ``high`` (the standing search's habit)."""
    found = bisect_boundary(lambda v: v <= 250.0, "force_n", 0.0, 100.0, 5.0,
                            check_low=False)
    assert found.trials[0].value == 100.0 and found.survived <= 250.0 < found.failed


@pytest.mark.parametrize("kwargs, field", [
    ({"low": 5.0, "high": 5.0}, "high"), ({"tolerance": 0.0}, "tolerance"),
    ({"low": -1.0}, "low"), ({"max_value": 50.0}, "max_value")])
def test_bad_search_parameters_are_named(kwargs, field):
    """Invalid search parameters raise ConfigError naming the field."""
    args = {"low": 0.0, "high": 100.0, "tolerance": 1.0, **kwargs}
    with pytest.raises(ConfigError, match=field):
        bisect_boundary(lambda v: True, "force_n", **args)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(boundary=st.floats(0.0, 5000.0), low=st.floats(0.0, 300.0),
       span=st.floats(1.0, 500.0), tolerance=st.floats(0.5, 50.0),
       bounded=st.booleans(), check_low=st.booleans())
def test_search_brackets_any_monotone_boundary(boundary, low, span, tolerance, bounded,
                                               check_low):
    """On any monotone rule ``value <= boundary`` the search ends with a bracket narrower
    than the tolerance that holds the boundary, unless it stopped at ``max_value`` or at a
    failed ``low``; driving :func:`boundary_trials` by hand gives the same trials."""
    high = low + span
    max_value = 4.0 * high if bounded else None

    def survives(value):
        return value <= boundary

    found = bisect_boundary(survives, "force_n", low, high, tolerance, max_value, check_low)
    if found.survived is not None and found.failed is not None and boundary >= low:
        assert found.failed - found.survived <= tolerance
        assert found.survived <= boundary < found.failed
    if found.failed is None:
        assert found.survived == max_value and survives(max_value)
    trials = boundary_trials("force_n", low, high, tolerance, max_value, check_low)
    value, tried = next(trials), []
    try:
        while True:
            tried.append(value)
            value = trials.send(survives(value))
    except StopIteration as stop:
        assert stop.value.as_dict() == found.as_dict()
    assert tried == [t.value for t in found.trials]
