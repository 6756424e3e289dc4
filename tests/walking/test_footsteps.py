"""FootstepPlan validation and timing; straight footholds."""

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.walking.footsteps import FootstepPlan, straight_footholds


def _plan(**kw):
    footholds, sides = straight_footholds(6, 0.3, 0.2)
    args = {"footholds": footholds, "sides": sides, "step_time": 0.5}
    args.update(kw)
    return FootstepPlan(**args)


def test_step_index_follows_timing():
    """Step k is active on [k T, (k+1) T); the last step stays active afterwards."""
    plan = _plan(start_time=1.0)
    assert plan.step_index(0.0) == 0
    assert plan.step_index(1.0) == 0
    assert plan.step_index(1.49) == 0
    assert plan.step_index(1.5) == 1
    assert plan.step_index(100.0) == plan.num_steps - 1
    assert plan.end_time == pytest.approx(1.0 + 6 * 0.5)


def test_straight_footholds_alternate_and_end_side_by_side():
    """Sides alternate, consecutive footholds advance by one step length, the last two pair."""
    footholds, sides = straight_footholds(6, 0.3, 0.2)
    assert sides == ("left", "right", "left", "right", "left", "right")
    np.testing.assert_allclose(np.diff(footholds[1:-1, 0]), 0.3)
    assert footholds[-1, 0] == footholds[-2, 0]
    np.testing.assert_allclose(np.abs(footholds[:, 1]), 0.1)


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"step_time": -0.5}, "step_time=-0.5"),
        ({"sides": ("left",) * 5}, "sides has 5"),
        ({"sides": ("left", "up", "left", "right", "left", "right")}, "sides\\[1\\]='up'"),
        ({"double_support_time": 0.6}, "double_support_time"),
    ],
)
def test_bad_plans_are_rejected(kw, match):
    """Negative stance time, wrong sides and too long double support raise ConfigError."""
    with pytest.raises(ConfigError, match=match):
        _plan(**kw)


def test_nan_foothold_is_rejected():
    """A NaN foothold raises a ValueError naming the field."""
    footholds, sides = straight_footholds(4, 0.3, 0.2)
    footholds[2, 1] = np.nan
    with pytest.raises(ValueError, match="footholds"):
        FootstepPlan(footholds, sides, 0.5)
