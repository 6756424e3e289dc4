"""Diagram tests of the whole-body walking systems: gait, DCM planner, swing feet, velocity
footstep source."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from loco_drake.systems.footstep_source import AddFootstepSource
from loco_drake.systems.gait_state_machine import AddGaitStateMachine
from loco_drake.systems.swing_foot_planner import AddSwingFootPlanner
from loco_drake.systems.velocity_footstep_source import AddVelocityFootstepSource
from loco_drake.systems.walking_planner import AddWalkingPlanner
from loco_drake.walking.footstep_generation import FootstepLimits, straight_walk
from loco_drake.walking.swing import FootReferences
from loco_drake.walking.walking_plan import WalkingDcmPlanner, WalkingPlanParams

MASS = 60.0


def _diagram(source_kind="fixed", com=None, step_adjustment=True, period=0.005):
    builder = DiagramBuilder()
    plan = straight_walk(num_steps=6, step_length=0.25, step_time=0.6,
                         double_support_time=0.15)
    if source_kind == "fixed":
        source = AddFootstepSource(builder, plan)
    else:
        source = AddVelocityFootstepSource(builder, num_steps=6, step_time=0.6,
                                           double_support_time=0.15, period=0.01)
        cmd = builder.AddSystem(ConstantVectorSource([0.3, 0.0, 0.2]))
        builder.Connect(cmd.get_output_port(), source.GetInputPort("velocity_command"))
        plan = source.initial_plan
    params = WalkingPlanParams(dz_vrp=0.8, step_adjustment=step_adjustment)
    xi0 = WalkingDcmPlanner(params).reference(plan, 0.0, plan.footholds).dcm
    com = np.concatenate([xi0, np.zeros(3)]) if com is None else com
    com_source = builder.AddSystem(ConstantVectorSource(com))
    gait = AddGaitStateMachine(builder, plan)
    planner = AddWalkingPlanner(builder, params, MASS, plan, period=period)
    swing = AddSwingFootPlanner(builder, plan, period=period)
    plan_out = source.GetOutputPort("footstep_plan")
    builder.Connect(plan_out, gait.GetInputPort("footstep_plan"))
    builder.Connect(plan_out, planner.GetInputPort("footstep_plan"))
    builder.Connect(plan_out, swing.GetInputPort("footstep_plan"))
    builder.Connect(com_source.get_output_port(), planner.GetInputPort("com_state"))
    builder.Connect(planner.GetOutputPort("footholds"), swing.GetInputPort("footholds"))
    diagram = builder.Build()
    return diagram, {"gait": gait, "planner": planner, "swing": swing, "source": source, "plan": plan}


def test_port_sizes_and_feedthrough():
    """Outputs have the documented sizes.  The CoM force is computed from the CoM state of
    the evaluation (direct feedthrough), the footholds only at replans (none), so the
    footholds → swing planner chain has no loop."""
    _, s = _diagram()
    planner, swing, gait = s["planner"], s["swing"], s["gait"]
    sizes = {"com_force_desired": 3, "dcm": 3, "dcm_reference": 3, "vrp_reference": 3,
             "ecmp_reference": 3, "step_index": 1}
    for name, size in sizes.items():
        assert planner.GetOutputPort(name).size() == size
    assert swing.GetOutputPort("foot_reference_vector").size() == 38
    assert swing.GetOutputPort("torso_reference").size() == 7
    assert gait.GetOutputPort("contact_state").size() == 2
    com_in = planner.GetInputPort("com_state").get_index()
    for name in ("com_force_desired", "dcm"):
        assert planner.HasDirectFeedthrough(com_in, planner.GetOutputPort(name).get_index())
    footholds_out = planner.GetOutputPort("footholds").get_index()
    for port in range(planner.num_input_ports()):
        assert not planner.HasDirectFeedthrough(port, footholds_out)
    assert swing.HasDirectFeedthrough(swing.GetInputPort("footholds").get_index(),
                                      swing.GetOutputPort("foot_reference_vector").get_index())
    assert gait.HasDirectFeedthrough(0, 0)  # a pure function of plan and time


@pytest.mark.parametrize("period", [0.004, 0.05, 0.3])
def test_sampled_plan_equals_replanning_every_tick(period):
    """Without step adjustment the held DCM plan is exact between replans: references,
    CoM force and foot references sampled from a plan made up to ``period`` [s] earlier
    (across touch-downs and lift-offs) equal those of replanning every millisecond."""
    every, s_every = _diagram(step_adjustment=False, period=0.001)
    held, s_held = _diagram(step_adjustment=False, period=period)
    sims = [Simulator(d) for d in (every, held)]
    for sim in sims:
        sim.Initialize()
    plan = s_every["plan"]
    times = np.linspace(0.013, plan.step_start(4) + 0.07, 23)
    names = ("com_force_desired", "dcm_reference", "vrp_reference", "ecmp_reference",
             "step_index")
    for t in times:
        values = []
        for sim, s in zip(sims, (s_every, s_held)):
            sim.AdvanceTo(t)
            ctx = sim.get_context()
            pctx = s["planner"].GetMyContextFromRoot(ctx)
            sctx = s["swing"].GetMyContextFromRoot(ctx)
            values.append([s["planner"].GetOutputPort(n).Eval(pctx) for n in names]
                          + [s["swing"].GetOutputPort("foot_reference_vector").Eval(sctx)])
        for a, b in zip(*values):
            np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-9)


def test_simulation_through_a_swing():
    """During the first swing the swing foot is off the ground and above its footholds;
    with the CoM on the reference DCM at rest the force is finite and mostly vertical."""
    diagram, s = _diagram(step_adjustment=False)
    plan = s["plan"]
    sim = Simulator(diagram)
    sim.Initialize()
    t_mid = plan.step_start(1) + plan.double_support_time + 0.2
    sim.AdvanceTo(t_mid)
    ctx = sim.get_context()
    gait, planner, swing = s["gait"], s["planner"], s["swing"]
    contact = gait.GetOutputPort("contact_state").Eval(gait.GetMyContextFromRoot(ctx))
    pctx = planner.GetMyContextFromRoot(ctx)
    sctx = swing.GetMyContextFromRoot(ctx)
    assert contact.tolist() == [0.0, 1.0]  # the left foot (foothold 0) swings in step 1
    refs = swing.GetOutputPort("foot_references").Eval(sctx)
    assert isinstance(refs, FootReferences)
    assert refs.left.X_WF.translation()[2] > 0.03 and refs.right.in_contact
    vec = swing.GetOutputPort("foot_reference_vector").Eval(sctx)
    np.testing.assert_allclose(vec[:3], refs.left.X_WF.translation())
    force = planner.GetOutputPort("com_force_desired").Eval(pctx)
    assert np.all(np.isfinite(force)) and force[2] > 0.5 * MASS * 9.81
    assert planner.GetOutputPort("step_index").Eval(pctx)[0] == 1.0
    ref = planner.GetOutputPort("ecmp_reference").Eval(pctx)
    assert abs(ref[1] - plan.footholds[1, 1]) < 0.02  # on the right (stance) foot


def test_step_adjustment_in_the_loop_respects_limits():
    """A CoM state far off the reference makes the planner adjust the next foothold, which
    stays within the reach and on its own side; the swing target follows it."""
    com = np.array([0.0, 0.0, 0.8, 0.4, 0.3, 0.0])
    diagram, s = _diagram(com=com)
    plan = s["plan"]
    sim = Simulator(diagram)
    sim.Initialize()
    sim.AdvanceTo(plan.step_start(1) + 0.4)
    ctx = sim.get_context()
    F = s["planner"].GetOutputPort("footholds").Eval(s["planner"].GetMyContextFromRoot(ctx))
    assert np.linalg.norm(F[2] - plan.footholds[2]) > 0.01
    limits = FootstepLimits()
    assert np.linalg.norm(F[2] - F[1]) <= limits.max_step_length + 1e-9
    assert F[2, 1] - F[1, 1] >= limits.min_step_width - 1e-9  # left foot stays left
    sim.AdvanceTo(plan.step_start(2) - 0.001)
    refs = s["swing"].GetOutputPort("foot_references").Eval(
        s["swing"].GetMyContextFromRoot(sim.get_context()))
    F = s["planner"].footholds(s["planner"].GetMyContextFromRoot(sim.get_context()))
    np.testing.assert_allclose(refs.left.X_WF.translation(), F[2], atol=2e-3)


def test_velocity_source_extrapolates_and_freezes():
    """The velocity source turns left while walking; footholds 0…k+1 stay frozen."""
    diagram, s = _diagram(source_kind="velocity")
    source = s["source"]
    sim = Simulator(diagram)
    sim.Initialize()
    ctx = sim.get_context()
    first = source.GetOutputPort("footstep_plan").Eval(source.GetMyContextFromRoot(ctx))
    assert first.footholds[2, 0] > 0.1  # walked forward
    assert first.yaws[2] == pytest.approx(2 * 0.2 * 0.6)  # the left foot opens the turn
    sim.AdvanceTo(1.3)  # step 2
    later = source.GetOutputPort("footstep_plan").Eval(source.GetMyContextFromRoot(ctx))
    np.testing.assert_allclose(later.footholds[:4], first.footholds[:4])
    planner = s["planner"]
    assert planner.GetOutputPort("step_index").Eval(planner.GetMyContextFromRoot(ctx))[0] == 2


def test_velocity_source_freezes_past_steps_when_the_command_changes():
    """After a command change in step k, footholds 0…k+1 keep their values and the later
    ones follow the new command."""
    from loco_drake.systems.velocity_footstep_source import VelocityFootstepSource

    source = VelocityFootstepSource(num_steps=8, step_time=0.6, double_support_time=0.15,
                                    period=0.01)
    sim = Simulator(source)
    ctx = sim.get_mutable_context()
    port = source.GetInputPort("velocity_command")
    port.FixValue(ctx, [0.3, 0.0, 0.0])
    sim.Initialize()
    sim.AdvanceTo(1.3)  # step 2
    before = source.GetOutputPort("footstep_plan").Eval(ctx)
    port.FixValue(ctx, [0.0, 0.0, 0.5])
    sim.AdvanceTo(1.35)
    after = source.GetOutputPort("footstep_plan").Eval(ctx)
    np.testing.assert_allclose(after.footholds[:4], before.footholds[:4])
    np.testing.assert_allclose(np.diff(before.footholds[1:-1, 0]), 0.18, atol=1e-12)
    assert after.yaws[-1] > 0.5 and np.all(before.yaws == 0.0)
