"""Property-based tests of the footstep generators: step count, alternating sides, the
kinematic limits and the side-by-side start and end hold on random valid inputs; invalid
inputs raise ConfigError naming the field."""

import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from property_helpers import (
    BAD_SCALARS,
    NON_FINITE,
    PROPERTY,
    assert_config_error,
    bad_arrays,
    finite,
    vectors,
)

from loco_drake.errors import ConfigError
from loco_drake.walking.footstep_generation import (
    FootstepLimits,
    alternating_sides,
    clamp_foothold,
    curved_walk,
    footholds_from_frames,
    make_plan,
    piecewise_constant_command,
    stairs_walk,
    straight_walk,
    turn_in_place,
    validate_footsteps,
    velocity_walk,
)
from loco_drake.walking.footsteps import LEFT, RIGHT, FootstepPlan, straight_footholds

SIDES = st.sampled_from([LEFT, RIGHT])
TIMING = st.fixed_dictionaries({
    "step_time": finite(0.3, 1.2), "double_support_time": finite(0.0, 0.25),
    "start_time": finite(-2.0, 2.0)})
EPS = 1e-9


def lateral_offsets(plan) -> np.ndarray:
    """Offset of foothold k across foot k-1 (in its frame), signed towards k's side."""
    out = []
    for k in range(1, plan.num_steps):
        yaw = plan.yaws[k - 1]
        d = plan.footholds[k, :2] - plan.footholds[k - 1, :2]
        lateral = -math.sin(yaw) * d[0] + math.cos(yaw) * d[1]
        out.append(lateral if plan.sides[k] == LEFT else -lateral)
    return np.array(out)


def assert_plan_invariants(plan, num_steps, first_side, limits, timing=None):
    """K footholds, alternating sides from ``first_side``, the limits between neighbours
    (no crossing, reach), start and end side by side, and the timing passed through."""
    assert plan.num_steps == num_steps == len(plan.sides) == len(plan.yaws)
    assert plan.sides == alternating_sides(num_steps, first_side)
    assert all(a != b for a, b in zip(plan.sides, plan.sides[1:]))
    assert np.isfinite(plan.footholds).all() and np.isfinite(plan.yaws).all()
    assert lateral_offsets(plan).min() >= limits.min_step_width - EPS
    steps = np.linalg.norm(np.diff(plan.footholds, axis=0), axis=1)
    assert steps.max() <= limits.max_step_length + EPS
    for timing_field, value in (timing or {}).items():
        assert getattr(plan, timing_field) == value
    validate_footsteps(plan.footholds, plan.sides, plan.yaws, limits)


@PROPERTY
@given(st.integers(3, 14), finite(-0.45, 0.5), finite(0.15, 0.45), finite(-math.pi, math.pi),
       vectors(2, -5.0, 5.0), SIDES, TIMING)
def test_straight_walk_invariants(num_steps, step_length, step_width, heading, start, side,
                                  timing):
    """A straight walk has num_steps alternating footholds step_length apart along the
    heading, the feet side by side (step_width apart) at both ends, yaw = heading, and
    respects the default limits."""
    assume(math.hypot(step_length, step_width) < 0.74)
    plan = straight_walk(num_steps, step_length, step_width, heading, start, side, **timing)
    assert_plan_invariants(plan, num_steps, side, FootstepLimits(), timing)
    np.testing.assert_allclose(plan.yaws, heading)
    F = plan.footholds
    for a, b in ((0, 1), (-2, -1)):
        np.testing.assert_allclose(np.linalg.norm(F[a] - F[b]), step_width, atol=1e-12)
    fwd = np.array([math.cos(heading), math.sin(heading)])
    np.testing.assert_allclose(np.diff(F[1:-1, :2] @ fwd), step_length, atol=1e-12)
    np.testing.assert_allclose(0.5 * (F[0, :2] + F[1, :2]), start, atol=1e-12)
    assert (F[:, 2] == 0.0).all()


@PROPERTY
@given(st.integers(3, 14), finite(0.05, 0.3), st.one_of(finite(1.0, 6.0), finite(-6.0, -1.0)),
       finite(0.15, 0.3), finite(-math.pi, math.pi))
def test_curved_walk_invariants(num_steps, step_length, radius, step_width, heading):
    """A curved walk turns by step_length/radius per step, starts with the foot inside
    the turn and keeps the alternation and the limits, or (a tight turn on narrow steps)
    refuses with a ConfigError naming the foothold that would cross: it never returns a
    plan that violates the limits."""
    try:
        plan = curved_walk(num_steps, step_length, radius, step_width, heading)
    except ConfigError as exc:
        assert "crosses the stance foot" in str(exc) and "footholds[" in str(exc)
        return
    assert_plan_invariants(plan, num_steps, LEFT if radius > 0 else RIGHT, FootstepLimits())
    np.testing.assert_allclose(np.diff(plan.yaws[1:-1]), step_length / radius, atol=1e-12)


@PROPERTY
@given(st.integers(2, 12), finite(-0.5, 0.5), finite(0.15, 0.4), finite(-math.pi, math.pi),
       vectors(2, -3.0, 3.0))
def test_turn_in_place_invariants(num_steps, yaw_per_step, step_width, heading, start):
    """Turning in place keeps every foot step_width/2 from the start point, changes the
    yaw by at most |yaw_per_step| per step and keeps the alternation and the limits."""
    plan = turn_in_place(num_steps, yaw_per_step, step_width, heading, start)
    assert_plan_invariants(plan, num_steps, LEFT if yaw_per_step >= 0 else RIGHT,
                           FootstepLimits())
    np.testing.assert_allclose(np.linalg.norm(plan.footholds[:, :2] - start, axis=1),
                               0.5 * step_width, atol=1e-12)
    assert np.abs(np.diff(plan.yaws)).max() <= abs(yaw_per_step) + 1e-12


@settings(PROPERTY, max_examples=30)
@given(st.lists(finite(-0.15, 0.15), min_size=1, max_size=8), finite(0.25, 0.4))
def test_stairs_walk_invariants(height_changes, tread_length):
    """On stairs there is one foothold per tread plus the two initial and final feet, each
    foothold stands on its tread's height and the limits hold."""
    plan, terrain = stairs_walk(height_changes, tread_length)
    n = len(height_changes)
    assert_plan_invariants(plan, n + 3, LEFT, FootstepLimits())
    heights = np.concatenate([[0.0], np.cumsum(height_changes)])
    np.testing.assert_allclose(plan.footholds[2:-1, 2], heights[1:], atol=1e-12)
    np.testing.assert_allclose(plan.footholds[:, 2],
                               terrain.height(plan.footholds[:, 0], plan.footholds[:, 1]))


@st.composite
def velocity_segments(draw):
    """Rows ``(t_start, v_x, v_y, ω_z)`` with increasing start times."""
    n = draw(st.integers(1, 4))
    starts = np.cumsum(draw(st.lists(finite(0.1, 2.0), min_size=n, max_size=n)))
    rows = [[t, draw(finite(-0.6, 0.8)), draw(finite(-0.3, 0.3)), draw(finite(-0.6, 0.6))]
            for t in starts]
    return np.array(rows)


@settings(PROPERTY, max_examples=40)
@given(velocity_segments(), st.integers(2, 14), finite(0.15, 0.3), SIDES, vectors(3, -1, 1))
def test_velocity_walk_respects_the_limits(segments, num_steps, step_width, side, start):
    """Footsteps from any velocity command have num_steps alternating footholds, each
    clamped into the reach of the previous one, and keep the foot yaws finite."""
    limits = FootstepLimits()
    command = piecewise_constant_command(segments)
    plan = velocity_walk(command, num_steps, step_width, start, side, limits=limits)
    assert_plan_invariants(plan, num_steps, side, limits)


@PROPERTY
@given(vectors(3, -2.0, 2.0), finite(-math.pi, math.pi), vectors(3, -3.0, 3.0), SIDES,
       finite(0.3, 1.0), finite(0.0, 0.2), finite(0.05, 0.5))
def test_clamp_foothold_lands_in_reach(stance, yaw, target, side, length, min_width, extra):
    """The clamped foothold keeps z, lies on the target's side of the stance foot between
    the lateral limits and within max_step_length (horizontally, given the height
    difference), and clamping it again changes nothing."""
    assume(abs(target[2] - stance[2]) < 0.5 * length)
    limits = FootstepLimits(length, min_width, min(min_width + extra, 0.9 * length))
    assume(limits.max_step_width > limits.min_step_width)
    p = clamp_foothold(stance, yaw, target, side, limits)
    assert p[2] == target[2]
    d = p[:2] - stance[:2]
    lateral = (-math.sin(yaw) * d[0] + math.cos(yaw) * d[1]) * (1.0 if side == LEFT else -1.0)
    assert limits.min_step_width - EPS <= lateral <= limits.max_step_width + EPS
    reach = math.sqrt(max(limits.max_step_length**2 - (p[2] - stance[2]) ** 2, 0.0))
    assert np.linalg.norm(d) <= max(reach, abs(lateral)) + EPS
    np.testing.assert_allclose(clamp_foothold(stance, yaw, p, side, limits), p, atol=1e-12)


@PROPERTY
@given(st.integers(0, 20), SIDES)
def test_alternating_sides(num_steps, side):
    """alternating_sides gives num_steps sides, alternating, from first_side."""
    sides = alternating_sides(num_steps, side)
    assert len(sides) == num_steps
    assert all(s == (side if k % 2 == 0 else ({LEFT, RIGHT} - {side}).pop())
               for k, s in enumerate(sides))


@PROPERTY
@given(st.integers(2, 12), finite(0.0, 0.4), finite(0.15, 0.3), SIDES)
def test_straight_footholds_alternate(num_steps, step_length, step_width, side):
    """straight_footholds gives num_steps alternating footholds step_width apart across the
    walking direction, a half first step, full steps after it and the last two side by
    side."""
    F, sides = straight_footholds(num_steps, step_length, step_width, first_side=side)
    assert F.shape == (num_steps, 3) and sides == alternating_sides(num_steps, side)
    np.testing.assert_allclose(np.abs(np.diff(F[:, 1])), step_width, atol=1e-12)
    np.testing.assert_allclose(F[-1, 0], F[-2, 0], atol=1e-12)
    if num_steps > 2:
        np.testing.assert_allclose(F[1, 0] - F[0, 0], 0.5 * step_length, atol=1e-12)
        np.testing.assert_allclose(np.diff(F[1:-1, 0]), step_length, atol=1e-12)


# ------------------------------------------------------------------------ invalid inputs

BAD_COUNTS = st.one_of(st.integers(-3, 2), st.sampled_from([3.0, 4.5, None, "5", True]),
                       NON_FINITE)
BAD_SIDES = st.sampled_from(["up", "", None, 0, "LEFT", ["left"]])


def bad_for(field: str, data):
    """A random invalid value for generator argument ``field``."""
    if field == "num_steps":
        return data.draw(BAD_COUNTS)
    if field == "start":
        return data.draw(bad_arrays((2,)))
    if field == "first_side":
        return data.draw(BAD_SIDES)
    if field in ("step_width", "step_time", "tread_length", "foot_length"):
        return data.draw(st.one_of(BAD_SCALARS, finite(-1.0, 0.0)))
    if field == "double_support_time":
        return data.draw(st.one_of(BAD_SCALARS, finite(-1.0, -1e-3), finite(1.0, 5.0)))
    if field == "limits":
        return data.draw(st.sampled_from(["default", 0.5, (0.7, 0.1, 0.4), {}]))
    if field == "radius":
        return data.draw(st.one_of(BAD_SCALARS, st.just(0.0)))
    if field == "height_fn":
        return data.draw(st.sampled_from([
            "flat", 3.0, lambda x, y: np.full(len(x) + 1, 0.0), lambda x, y: np.nan * x,
            lambda x, y: "high"]))
    return data.draw(BAD_SCALARS)


@settings(PROPERTY, max_examples=120)
@given(st.data())
def test_invalid_generator_arguments_raise_config_error(data):
    """Each footstep generator rejects an invalid argument (bad count, NaN/inf, wrong type,
    non-positive width or time, bad side, bad limits or height function) with a
    ConfigError naming it, never another exception type."""
    generators = {
        straight_walk: ("num_steps", "step_length", "step_width", "heading", "start",
                        "first_side", "limits", "height_fn", "step_time",
                        "double_support_time", "start_time"),
        curved_walk: ("num_steps", "step_length", "radius", "step_width", "heading", "start",
                      "limits", "height_fn", "step_time"),
        turn_in_place: ("num_steps", "yaw_per_step", "step_width", "heading", "start",
                        "limits", "height_fn", "start_time"),
        stairs_walk: ("tread_length", "step_width", "foot_length", "limits", "step_time"),
        velocity_walk: ("num_steps", "step_width", "first_side", "limits", "height_fn",
                        "step_time", "double_support_time", "start_time"),
    }
    generator = data.draw(st.sampled_from(list(generators)), label="generator")
    field = data.draw(st.sampled_from(generators[generator]), label="field")
    kwargs = {field: bad_for(field, data)}
    if field == "num_steps" and kwargs[field] == 2 and generator in (turn_in_place,
                                                                     velocity_walk):
        kwargs[field] = 1  # two steps (the initial stance) are a valid plan here
    if generator is velocity_walk:
        kwargs["command"] = lambda t: (0.3, 0.0, 0.1)
    if generator is stairs_walk and field == "foot_length":
        kwargs["tread_length"] = 0.3
    assert_config_error(generator, field, **kwargs)


@PROPERTY
@given(st.data())
def test_invalid_velocity_commands_raise_config_error(data):
    """A command that is not callable, or returns NaN/inf or the wrong number of values,
    makes velocity_walk raise ConfigError naming the command; bad segments make
    piecewise_constant_command raise one naming them."""
    bad = data.draw(st.sampled_from([
        None, "forward", (0.3, 0.0, 0.0), lambda t: (math.nan, 0.0, 0.0),
        lambda t: (0.3, 0.0), lambda t: (0.3, math.inf, 0.0), lambda t: "fast"]))
    assert_config_error(velocity_walk, "command", bad, num_steps=5)
    segments = data.draw(st.one_of(bad_arrays((2, 4)), st.just([[1.0, 0, 0, 0], [0.5, 0, 0, 0]])))
    assert_config_error(piecewise_constant_command, "segments", segments)


@PROPERTY
@given(vectors(3, -1.0, 1.0), finite(-3.0, 3.0), vectors(3, -1.0, 1.0), st.data())
def test_invalid_clamp_inputs_raise_config_error(stance, yaw, target, data):
    """clamp_foothold rejects a NaN/inf or misshaped stance or target, a bad yaw, side or
    limits with a ConfigError naming it."""
    args = {"stance": stance, "stance_yaw": yaw, "target": target, "side": LEFT,
            "limits": FootstepLimits()}
    field = data.draw(st.sampled_from(list(args)))
    args[field] = data.draw({
        "stance": bad_arrays((3,)), "target": bad_arrays((3,)), "stance_yaw": BAD_SCALARS,
        "side": BAD_SIDES, "limits": st.sampled_from([None, "default", 0.7]),
    }[field])
    assert_config_error(clamp_foothold, field, **args)


@PROPERTY
@given(st.integers(3, 8), st.data())
def test_invalid_footstep_lists_raise_config_error(num_steps, data):
    """validate_footsteps / make_plan / FootstepPlan / footholds_from_frames reject NaN or
    misshaped footholds, frames and yaws, bad or miscounted sides, bad limits, crossing
    feet and steps out of reach with a ConfigError naming the field."""
    plan = straight_walk(num_steps)
    F, sides, Y = plan.footholds.copy(), plan.sides, plan.yaws.copy()
    case = data.draw(st.sampled_from(
        ["footholds", "sides", "yaws", "limits", "crossing", "reach"]))
    if case == "footholds":
        bad = data.draw(bad_arrays(F.shape))
        for fn in (validate_footsteps, make_plan):
            assert_config_error(fn, "footholds", bad, sides, Y)
        assert_config_error(FootstepPlan, "footholds", bad, sides, 0.8)
        assert_config_error(footholds_from_frames, "frames", bad, sides, 0.2)
    elif case == "sides":
        bad = data.draw(st.sampled_from([None, 3, sides[:-1], ("left",) * num_steps,
                                         ("up",) + sides[1:]]))
        assert_config_error(validate_footsteps, "sides", F, bad, Y)
        if bad != ("left",) * num_steps:  # a plan need not alternate
            assert_config_error(FootstepPlan, "sides", F, bad, 0.8)
            assert_config_error(footholds_from_frames, "sides", np.zeros((num_steps, 3)), bad,
                                0.2)
    elif case == "yaws":
        bad = data.draw(bad_arrays(Y.shape))
        reshapable = isinstance(bad, np.ndarray) and bad.ndim != 1 and bad.size == len(F)
        if bad is not None and not reshapable:  # (K, 1) yaws are flattened; None means 0
            assert_config_error(validate_footsteps, "yaws", F, sides, bad)
        if bad is not None:
            assert_config_error(FootstepPlan, "yaws", F, sides, 0.8, bad)
    elif case == "limits":
        assert_config_error(validate_footsteps, "limits", F, sides, Y,
                            data.draw(st.sampled_from(["default", 0.5, {}])))
        field = data.draw(st.sampled_from(["max_step_length", "min_step_width",
                                           "max_step_width"]))
        assert_config_error(FootstepLimits, field, **{field: data.draw(BAD_SCALARS)})
    elif case == "crossing":
        k = data.draw(st.integers(1, num_steps - 1))
        F[k, 1] = F[k - 1, 1] - 0.05 if sides[k] == LEFT else F[k - 1, 1] + 0.05
        assert_config_error(validate_footsteps, f"footholds[{k}]", F, sides, Y)
    else:
        k = data.draw(st.integers(1, num_steps - 1))
        F[k, 0] += 2.0
        assert_config_error(validate_footsteps, f"footholds[{k}]", F, sides, Y)


@PROPERTY
@given(st.data())
def test_invalid_straight_footholds_raise_config_error(data):
    """straight_footholds rejects a bad count, width, length, heading, start or side with
    a ConfigError naming it."""
    field = data.draw(st.sampled_from(
        ["num_steps", "step_length", "step_width", "heading", "start", "first_side"]))
    args = {"num_steps": 5, "step_length": 0.3, "step_width": 0.2}
    args[field] = bad_for(field, data) if field != "step_length" else data.draw(BAD_SCALARS)
    if field == "num_steps" and args[field] == 2:
        args[field] = 1
    assert_config_error(straight_footholds, field, **args)
