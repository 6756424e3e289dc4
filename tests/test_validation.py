"""Input validation helpers reject bad values with messages naming field and value."""

import numpy as np
import pytest

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array, check_choice, check_positive


def test_nan_is_rejected_with_field_name():
    """A NaN entry raises ConfigError (a ValueError) naming the field."""
    with pytest.raises(ValueError, match="foothold"):
        as_finite_array("foothold", [0.0, np.nan, 0.0])


def test_shape_is_checked():
    """A free dimension accepts any length; a fixed one does not."""
    assert as_finite_array("w", np.zeros((5, 3)), (None, 3)).shape == (5, 3)
    with pytest.raises(ConfigError, match="shape"):
        as_finite_array("w", np.zeros((5, 2)), (None, 3))


def test_positive_and_choice():
    """Non-positive numbers and unknown choices are rejected, showing the value."""
    assert check_positive("dz_vrp", 0.8) == 0.8
    with pytest.raises(ConfigError, match=r"dz_vrp=-1"):
        check_positive("dz_vrp", -1)
    with pytest.raises(ConfigError, match="'moon'"):
        check_choice("scenario", "moon", {"flat", "crater"})
