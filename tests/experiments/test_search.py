"""The shared boundary search: bracketing, bisection, bounds and one result shape."""

import pytest

from loco_drake.errors import ConfigError
from loco_drake.experiments.search import bisect_boundary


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
