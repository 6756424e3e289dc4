"""Walking campaigns: the push onset in the mid-walk step and the walk config of a case."""

import numpy as np
import pytest

from loco_drake.campaigns.campaign import plan_campaign
from loco_drake.campaigns.cases import case_config, walk_plan
from loco_drake.campaigns.spec import PushCampaignSpec
from loco_drake.errors import ConfigError


@pytest.fixture(scope="module")
def walk_campaign():
    """The plan of a walking campaign of 2 phases, 2 directions, 1 force."""
    spec = PushCampaignSpec(experiment="walk", angles=[0.0, 135.0], magnitudes=[80.0],
                            phases=[0.0, 0.5], durations=[0.1])
    return plan_campaign(spec)


def test_walk_onsets_are_phases_of_the_mid_walk_step(walk_campaign):
    """Each walking case's push starts at ``step_start(k) + phase * step_time`` of the
    scenario's footstep plan, k = num_steps // 2 (the flat preset: 14 footholds of 0.8 s,
    so step 7 starts at 5.6 s)."""
    plan = walk_plan(walk_campaign.config)
    k = plan.num_steps // 2
    assert (plan.num_steps, plan.step_time, k) == (14, 0.8, 7)
    for chain in walk_campaign.chains:
        phase = chain.key[1]
        assert chain.push_start_s == pytest.approx(plan.step_start(k) + phase * 0.8)
    assert sorted({c.push_start_s for c in walk_campaign.chains}) == pytest.approx([5.6, 6.0])


def test_walk_case_config_pushes_the_pelvis_at_the_angle(walk_campaign):
    """The walk config of a case carries the case's force, angle, onset and length: its
    push vector points along the angle in the ground plane."""
    case = next(c for c in (ch.next_case() for ch in walk_campaign.chains)
                if c.angle_deg == 135.0 and c.phase == 0.5)
    config = case_config(case)
    assert (config.push.force, config.push.angle, config.push.start, config.push.duration) \
        == (80.0, 135.0, 6.0, 0.1)
    assert np.allclose(config.push.vector, 80.0 * np.array([-1.0, 1.0, 0.0]) / np.sqrt(2))


def test_walk_onset_after_the_end_is_named():
    """An onset at or after the end of a shortened walk is a ConfigError naming the
    phase."""
    spec = PushCampaignSpec(experiment="walk", magnitudes=[80.0], phases=[0.5], duration=2.0)
    with pytest.raises(ConfigError, match=r"phases\[0\]=0.5: the push at t=6 s"):
        plan_campaign(spec)
