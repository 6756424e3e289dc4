"""Walking the stairs of Fig. 5.12: swing references that clear the risers, and the
closed-loop walk of the ``stairs`` scenario (slow)."""

import numpy as np
import pytest

from loco_drake.walking.footstep_generation import (
    FIG_5_12_HEIGHT_CHANGES,
    stairs_walk,
    straight_walk,
)
from loco_drake.walking.swing import FootTrajectoryPlanner, SwingParams

#: Sole-corner sphere centres ahead of / behind the sole centre [m] plus their radius.
TOE, HEEL = 0.11 + 0.005, -0.11 - 0.005


def _swings(plan, params):
    """The swing trajectory of every step of ``plan`` as created at lift-off."""
    planner = FootTrajectoryPlanner(params)
    out = []
    for k in range(1, plan.num_steps - 1):
        t = plan.step_start(k) + plan.double_support_time + 1e-6
        trajectory, step = planner.update(plan, plan.footholds, t, None)
        assert step == k
        out.append(trajectory)
    return out


def _riser_margin(trajectory, height, samples=400):
    """Smallest height [m] of the swing sole above the ground under its toe and heel
    spheres, over the ground of other treads than the one the foot is leaving (first half)
    or landing on (second half)."""
    margin = np.inf
    for t in np.linspace(trajectory.t0, trajectory.t1, samples)[1:-1]:
        p = trajectory.position(t)[0]
        for dx in (TOE, HEEL):
            h = float(height(p[0] + dx, p[1]))
            own = trajectory.start[2] if t < trajectory.t_mid else trajectory.target[2]
            if abs(h - own) > 1e-9:
                margin = min(margin, p[2] - h)
    return margin


@pytest.mark.parametrize("tread, clearance, bound", [(0.32, None, 0.02), (0.28, 0.15, 0.03)])
def test_stair_swings_clear_every_riser(tread, clearance, bound):
    """On the Fig. 5.12 stairs every swing reference keeps the toe and heel spheres at
    least ``bound`` [m] above the treads it passes (with the stairs scenario's clearance on
    its 0.32 m treads, and with 0.15 m on 0.28 m treads); the thesis shape, x/y moving over
    the whole swing, hits the risers by more than 5 cm."""
    from loco_drake.experiments.walk.experiment import WALK

    if clearance is None:
        clearance = WALK.make_config("stairs").swing.clearance
    plan, terrain = stairs_walk(FIG_5_12_HEIGHT_CHANGES, tread, step_width=0.18,
                                step_time=1.2, double_support_time=0.3)
    params = SwingParams(clearance)
    margins = [_riser_margin(s, terrain.height) for s in _swings(plan, params)]
    assert min(margins) >= bound, np.round(margins, 3)
    level = SwingParams(clearance, step_lift_fraction=0.0, step_land_fraction=0.0)
    assert min(_riser_margin(s, terrain.height) for s in _swings(plan, level)) < -0.05


def test_stair_swing_rises_first_and_lands_vertically():
    """A swing onto a higher tread keeps x, y at rest until t_lift and after t_land, z rises
    in the meantime, and the reference is C² at both junctions; a swing over a higher
    stance tread clears that tread (not only the two footholds)."""
    plan, _ = stairs_walk(FIG_5_12_HEIGHT_CHANGES, 0.32, step_width=0.18, step_time=1.2,
                          double_support_time=0.3)
    swings = _swings(plan, SwingParams(0.15))
    s = swings[1]  # foothold 1 (z = 0) to foothold 3 (z = 0.24)
    assert s.t0 < s.t_lift < s.t_mid < s.t_land < s.t1
    p, v, _ = s.position(0.5 * (s.t0 + s.t_lift))
    np.testing.assert_allclose(p[:2], s.start[:2], atol=1e-12)
    np.testing.assert_allclose(v[:2], 0.0, atol=1e-12)
    assert p[2] > s.start[2] + 0.01 and v[2] > 0.1
    p, v, _ = s.position(0.5 * (s.t_land + s.t1))
    np.testing.assert_allclose(p[:2], s.target[:2], atol=1e-12)
    for tj in (s.t_lift, s.t_land):
        for before, after in zip(s.position(tj - 1e-9), s.position(tj + 1e-9)):
            np.testing.assert_allclose(before, after, atol=1e-5)
    over = swings[3]  # foothold 3 (0.24) to 5 (0.24) past the stance foot on 0.36
    assert over.position(over.t_mid)[0][2] == pytest.approx(0.36 + 0.15, abs=1e-9)


def test_level_swing_keeps_the_thesis_shape_and_resolves_during_lift():
    """On flat ground the swing moves horizontally from lift-off (the thesis' 5th-order
    polynomial over the whole swing); a stair swing re-solved before t_lift still rests
    until t_lift and lands on the new target."""
    plan = straight_walk(num_steps=6, step_length=0.3)
    flat = _swings(plan, SwingParams())[1]
    assert flat.t_lift == flat.t0 and flat.t_land == flat.t1
    assert np.linalg.norm(flat.position(flat.t0 + 0.05)[1][:2]) > 0.05
    stairs, _ = stairs_walk(FIG_5_12_HEIGHT_CHANGES, 0.32, step_width=0.18)
    s = _swings(stairs, SwingParams(0.15))[1]
    new = s.target + np.array([0.03, -0.02, 0.0])
    r = s.resolve(s.t0 + 0.25 * (s.t_lift - s.t0), new)
    np.testing.assert_allclose(r.position(0.5 * (s.t0 + s.t_lift))[0][:2], s.start[:2])
    p, v, _ = r.position(s.t1 - 1e-9)
    np.testing.assert_allclose(p, new, atol=1e-7)
    np.testing.assert_allclose(v, 0.0, atol=1e-6)


@pytest.mark.slow
def test_stairs_scenario_walks_fig_5_12():
    """The ``stairs`` scenario (Fig. 5.12: +12 +12 +12 −12 −12 −12 +10 +5 +3 −18 cm) in closed
    loop: no fall, every planned step completed, no QP failure, DCM error rms ≤ 2 cm, final
    pelvis within 5 cm of where the plan ends, every foot within 5 cm of its target."""
    from loco_drake.experiments import run_experiment
    from loco_drake.experiments.walk.experiment import WALK

    m = run_experiment(WALK, WALK.make_config("stairs"), html=False, progress=False).metrics
    assert m["fell"] is False
    assert m["steps_completed"] == m["steps_planned"] == len(FIG_5_12_HEIGHT_CHANGES) + 1
    assert m["qp"]["failures"] == 0
    assert m["dcm_error_rms_m"] <= 0.02
    assert m["final_pelvis_error_m"] <= 0.05
    assert m["foothold_error_max_m"] <= 0.05
