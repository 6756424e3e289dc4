"""Whole-body BID running: scenario validation, diagram contract, a short closed-loop run."""

import pytest

from loco_drake.errors import ConfigError, InfeasibleError
from loco_drake.experiments import run_experiment
from loco_drake.experiments.run.diagram import MakeRunningDiagram
from loco_drake.experiments.run.experiment import RUN
from loco_drake.experiments.run.scenario import (
    JoystickConfig,
    RunningObserverConfig,
    RunScenario,
)


def test_bad_speeds_name_the_limit():
    """A negative speed is a ConfigError naming the field; an unreachable one an
    InfeasibleError naming the gait-design limit."""
    with pytest.raises(ConfigError, match="speed=-1.0"):
        RUN.make_config("flat", joystick=JoystickConfig(speed=-1.0))
    with pytest.raises(InfeasibleError, match="max_stride"):
        RUN.make_config("flat", joystick=JoystickConfig(speed=40.0))
    with pytest.raises(ConfigError, match="torque_limits"):
        RunScenario(torque_limits="none")
    with pytest.raises(ConfigError, match="scenario"):
        RUN.make_config("moonwalk")
    with pytest.raises(ConfigError, match="reference_leash"):
        RunScenario(joystick=JoystickConfig(reference_leash=[0.1, -0.1]))
    with pytest.raises(ConfigError, match="reference_leash"):
        RunScenario(joystick=JoystickConfig(reference_leash=[0.1]))
    with pytest.raises(ConfigError, match=r"observer\.stance_share=1.5"):
        RunScenario(observer=RunningObserverConfig(stance_share=1.5))


def test_bad_types_and_nested_fields_are_named_config_errors(tmp_path):
    """NaN, a string gain and an unknown contact approximation are ConfigErrors naming the
    field; a user's YAML file names the file and the field."""
    import dataclasses

    from pydrake.multibody.plant import MultibodyPlantConfig

    from loco_drake.experiments.config import SimulationConfig

    with pytest.raises(ConfigError, match="speed=nan"):
        RUN.make_config("flat", joystick=JoystickConfig(speed=float("nan")))
    with pytest.raises(ConfigError, match=r"observer\.gain='10'"):
        RUN.make_config("flat", observer=RunningObserverConfig(gain="10"))
    with pytest.raises(ConfigError, match=r"swing\.touchdown_speed=-0\.5"):
        RUN.make_config("flat", swing={"touchdown_speed": -0.5})
    assert RUN.make_config("flat", swing={"touchdown_speed": 0.5}).swing.params() \
        .touchdown_speed == 0.5
    plant = MultibodyPlantConfig(time_step=1e-3, discrete_contact_approximation="magic")
    with pytest.raises(ConfigError, match="simulation.plant.discrete_contact_approximation"):
        RUN.make_config("flat", simulation=SimulationConfig(plant=plant))
    config = RUN.make_config("flat")
    with pytest.raises(ConfigError, match="simulation.controller_period"):
        dataclasses.replace(config, simulation=dataclasses.replace(config.simulation,
                                                                   controller_period=-1.0))
    path = tmp_path / "mine.yaml"
    path.write_text("joystick: {speed: 1.0}\nwalk_run_walk:\n  walk_steps: two\n")
    with pytest.raises(ConfigError, match=r"mine\.yaml.*walk_steps"):
        RUN.load_config(path)
    path.write_text("simulation:\n  plant:\n    discrete_contact_approximation: magic\n")
    with pytest.raises(ConfigError, match="simulation.plant.discrete_contact_approximation"):
        RUN.load_config(path)
    path.write_text("joystick:\n  speed: 1.0\n")
    assert RUN.load_config(path).name == "mine" and RUN.load_config(path).joystick.speed == 1.0


def test_every_named_scenario_validates():
    """Each preset builds a valid, feasible configuration."""
    for name in RUN.presets():
        assert RUN.make_config(name).name == name


def test_planner_and_controller_have_no_direct_feedthrough():
    """The running planner and the QP controller publish from state only (no algebraic
    loop through the plant)."""
    built = MakeRunningDiagram(RUN.make_config("hop", duration=1.0))
    for system in (built.planner, built.controller):
        assert not system.HasAnyDirectFeedthrough(), system.get_name()


def test_walk_run_walk_validates_and_launches_in_a_walking_single_support():
    """The transition fields are checked; the launch is the single support of the walking
    step ``walk_steps``; the diagram holds the mode switch and both walking chains."""
    import dataclasses

    walk = RUN.make_config("walk-run-walk").walk_run_walk
    with pytest.raises(ConfigError, match=r"walk_run_walk\.walk_steps"):
        RUN.make_config("walk-run-walk", walk_run_walk=dataclasses.replace(walk, walk_steps=1))
    with pytest.raises(ConfigError, match=r"walk_run_walk\.handover_after"):
        RUN.make_config("walk-run-walk",
                        walk_run_walk=dataclasses.replace(walk, handover_after=1.0))
    scenario = RUN.make_config("walk-run-walk")
    walk = scenario.walk_run_walk
    assert walk.launch_time == pytest.approx(
        walk.walk_steps * walk.step_time + walk.double_support)
    built = RUN.build(scenario)  # the walk → run → walk builder
    assert built.mode_switch.launch_time == walk.launch_time
    assert set(built.walk_chains) == {"walk_in", "walk_out"}
    assert not built.planner.HasAnyDirectFeedthrough()


@pytest.mark.slow
@pytest.mark.parametrize("torque_limits", ["off", "model"])
def test_walk_run_walk_launches_runs_and_walks_to_a_stop(torque_limits):
    """Walking, a launch into BID running that reaches at least 1.8 m/s, the hand-over at a
    running touch-down and DCM walking to a stop: no fall, no QP failure, standing still in
    the walking-out mode at the end; with the torque limits off and with the model's
    (then with ``torque_limited_gait``, and no torque beyond a limit)."""

    scenario = RUN.make_config("walk-run-walk", torque_limits=torque_limits)
    metrics = run_experiment(RUN, scenario, html=False, progress=False).metrics
    if torque_limits == "model":
        assert metrics["torque_ratio_max"] <= 1.0 + 1e-9
    assert metrics["fell"] is False
    assert metrics["qp"]["failures"] == 0
    tr = metrics["transition"]
    assert tr["running_stances"] >= 10
    assert tr["peak_speed_mps"] >= 1.8
    assert tr["handover_time_s"] is not None and tr["handover_time_s"] >= 8.2
    assert tr["final_mode"] == "walk_out"
    assert tr["walked_after_handover_s"] >= 1.0
    assert tr["final_speed_mps"] < 0.2


@pytest.mark.slow
def test_short_run_keeps_flight_phases_without_qp_failures():
    """A 4.5 s run (ramp to 2 m/s in 1.5 s, then steady; ≥ 8 strides, a stride being one
    stance plus its flight as in f_flight = T_f / (T_s + T_f)): no fall, no QP failure, at
    least 30 % of each steady stride in flight, steady speed near the target."""

    scenario = RUN.make_config("flat", duration=4.5, joystick=JoystickConfig(ramp_time=1.5),
                               torque_limits="off")
    metrics = run_experiment(RUN, scenario, html=False, progress=False).metrics
    assert metrics["fell"] is False
    assert metrics["qp"]["failures"] == 0
    assert metrics["steps_completed"] >= 8
    assert metrics["strides_measured"] >= 3
    assert metrics["flight_fraction_min"] >= 0.3
    assert abs(metrics["speed_steady_mps"] - 2.0) < 0.2
    assert metrics["foothold_error_max_m"] < 0.05


def test_stance_force_leaves_the_estimated_perturbation_to_it():
    """With an observer the push scenario connects the estimate to the planner; in stance
    the commanded leg force is the frozen profile's m(ẍ - g) minus the estimate F̂, in
    flight zero."""
    import numpy as np

    from loco_drake.running.gait_phase import FLIGHT, STANCE, GaitState
    from loco_drake.running.run_memory import stance_leg_force
    from loco_drake.systems.running_controller import WholeBodyRunMemory

    built = MakeRunningDiagram(RUN.make_config("push", duration=1.0,
                                               observer=RunningObserverConfig(enabled=True)))
    planner = built.planner
    assert planner.GetInputPort("perturbation_estimate").HasValue(
        planner.GetMyContextFromRoot(built.diagram.CreateDefaultContext()))
    ctrl = planner.controller
    com = np.array([0.0, 0.0, 0.95, 1.0, 0.0, 0.0])
    memory = ctrl.initial_memory(com, [[0, 0.08, 0], [0, -0.08, 0]])
    memory = ctrl.step(memory, 0.0, com, GaitState(FLIGHT, 0.0, 0))
    t_td = memory.plan.time_to_touchdown
    td = memory.plan.touchdown_states[0].ravel()
    stance = ctrl.step(memory, t_td, td, GaitState(STANCE, t_td, 1))
    context = planner.CreateDefaultContext()
    f_hat = np.array([-150.0, 20.0, 5.0])
    old = planner.memory(context)
    context.SetTime(t_td + 0.05)
    for bid, expected in ((stance, stance_leg_force(stance, t_td + 0.05, ctrl.params.mass,
                                                    False) - f_hat),
                          (memory, np.zeros(3))):
        context.get_mutable_abstract_state(0).set_value(WholeBodyRunMemory(bid, old.feet, f_hat))
        np.testing.assert_allclose(
            planner.GetOutputPort("com_force_desired").Eval(context), expected, atol=1e-9)
    assert np.linalg.norm(expected) == 0.0 and stance.contact.any()


@pytest.mark.slow
def test_push_recovery_keeps_the_com_near_the_reanchored_reference():
    """The Fig. 6.15 pushes (-150 N backwards for 1.5 s, 80 N sideways for 1 s) at 2 m/s with
    the observer's estimate left to the push in stance: no fall, no QP failure, the CoM within
    0.5 m behind and 0.2 m beside the reference the targets follow, which the pushes set back
    (the time-anchored joystick runs away)."""

    metrics = run_experiment(RUN, RUN.make_config("push"), html=False,
                             progress=False).metrics
    assert metrics["fell"] is False
    assert metrics["qp"]["failures"] == 0
    err = metrics["com_error"]
    assert err["reference"]["x_min"] > -0.5
    assert err["reference"]["y_abs_max"] < 0.2
    assert err["joystick"]["x_min"] < err["reference"]["x_min"] - 0.2


@pytest.mark.slow
def test_push_recovery_at_the_thesis_speed_in_time_shifted_runs(tmp_path):
    """Fig. 6.15 at the thesis' 3 m/s (``push --speed 3``, the default controller mode):
    with both pushes shifted by 0, 0.05, ..., 0.25 s at least 5 of the 6 runs recover, each
    without a QP failure; once recovered the CoM settles behind the reference the targets
    follow, as in the thesis (a steady error of about 0.1 m in x), and the Fig. 6.15 plot
    is written."""
    recovered = []
    for shift in (0.0, 0.05, 0.10, 0.15, 0.20, 0.25):
        forces = [[3.0 + shift, 4.5 + shift, -150.0, 0.0, 0.0],
                  [5.5 + shift, 6.5 + shift, 0.0, 80.0, 0.0]]
        config = RUN.make_config("push", joystick={"speed": 3.0}, forces=forces)
        out = tmp_path / f"shift_{shift:.2f}"
        metrics = run_experiment(RUN, config, out, html=False, progress=False).metrics
        assert (out / "com_error.png").stat().st_size > 10_000
        if metrics["fell"]:
            continue
        recovered.append(shift)
        assert metrics["qp"]["failures"] == 0
        steady = metrics["com_error"]["after_pushes"]
        assert -0.3 < steady["x_mean"] < 0.0 and steady["y_abs_max"] < 0.1
    assert len(recovered) >= 5, f"recovered with shifts {recovered} only"


def test_com_error_metrics_windows_before_during_and_after_the_pushes():
    """Fig. 6.15's errors: during the pushes against the reference and the joystick, the
    steady error over the second before the first push and from 1 s after the last one
    (none when the run ends, or falls, too soon after it)."""
    from types import SimpleNamespace

    import numpy as np

    from loco_drake.experiments.run.metrics import com_error_metrics

    t = np.arange(0.0, 10.0005, 0.01)
    reference = np.zeros((t.size, 5))
    joystick = np.zeros((t.size, 5))
    joystick[:, 0] = 0.2 * np.maximum(t - 3.0, 0.0)  # runs away from the pushed robot
    com = np.zeros((t.size, 3))
    com[:, 0] = np.where(t < 3.0, -0.1, np.where(t < 7.5, -0.3, -0.12))
    com[:, 1] = np.where((t >= 5.5) & (t < 6.5), 0.05, 0.0)
    log = SimpleNamespace(t=t, com=com, reference=reference, joystick=joystick)
    scenario = SimpleNamespace(forces=[[3.0, 4.5, -150.0, 0.0, 0.0],
                                       [5.5, 6.5, 0.0, 80.0, 0.0]])
    err = com_error_metrics(scenario, log, 10.0)["com_error"]
    assert err["before_push"]["x_mean"] == pytest.approx(-0.1)
    assert err["reference"]["x_min"] == pytest.approx(-0.3)
    assert err["reference"]["y_abs_max"] == pytest.approx(0.05)
    assert err["joystick"]["x_min"] == pytest.approx(-0.12 - 0.2 * 7.0)  # at the end
    after = err["after_pushes"]  # from 7.5 s
    assert after["x_mean"] == pytest.approx(-0.12) and after["x_min"] == pytest.approx(-0.12)
    assert com_error_metrics(scenario, log, 7.9)["com_error"]["after_pushes"] is None
    assert com_error_metrics(SimpleNamespace(forces=[]), log, 10.0) == {}


def test_stance_limit_metrics_count_saturation_force_ratio_and_landing_height():
    """Saturation is counted over the stance ticks only, the vertical force ratio is the
    QP's foot force over the desired one, the landing sole height is read at the first
    stance tick of each foot, and the swing lag at the sample before it (horizontal)."""
    from types import SimpleNamespace

    import numpy as np

    from loco_drake.experiments.run.metrics import stance_limit_metrics

    t = np.arange(6) * 0.002
    contact = np.array([[0, 0], [1, 0], [1, 0], [0, 0], [0, 1], [0, 1]], dtype=float)
    actuation = np.array([[200, 0], [200, 50], [100, 100], [200, 0], [0, 100], [0, 0]],
                         dtype=float)
    wrenches = np.zeros((6, 12))
    wrenches[[1, 2], 5] = 500.0
    wrenches[[4, 5], 11] = 250.0
    desired = np.zeros((6, 3))
    desired[[1, 2, 4, 5], 2] = 1000.0
    soles = np.zeros((6, 2, 3))
    soles[1, 0, 2] = 0.02
    soles[4, 1, 2] = 0.01
    # the swing references the soles trail at the sample before each touch-down: the left
    # 30 mm ahead and 40 mm aside (50 mm), the right 10 mm ahead; other samples far off
    references = np.full((6, 38), 9.0)
    soles[0, 0, :2] = [1.0, 0.5]
    references[0, 0:2] = [1.03, 0.54]
    soles[3, 1, :2] = [2.0, -0.5]
    references[3, 19:21] = [2.01, -0.5]
    log = SimpleNamespace(t=t, contact_state=contact, actuation=actuation,
                          foot_wrenches=wrenches, com_force_desired=desired, soles=soles,
                          foot_references=references)
    out = stance_limit_metrics(log, ["left_knee", "left_ankle_pitch"], [200.0, 100.0], 1.0,
                               {"knee": ["left_knee"], "ankle_pitch": ["left_ankle_pitch"],
                                "hip_yaw": ["not_actuated"]})
    assert out["saturated_in_stance"]["knee"] == pytest.approx(1 / 4)
    assert out["saturated_in_stance"]["ankle_pitch"] == pytest.approx(2 / 4)
    assert out["vertical_force_ratio"] == pytest.approx(0.375)
    assert out["touchdown_sole_height_mm"]["max"] == pytest.approx(20.0)
    assert out["touchdown_sole_height_mm"]["median"] == pytest.approx(15.0)
    lag = out["touchdown_swing_lag_mm"]
    assert lag["max"] == pytest.approx(50.0)
    assert lag["median"] == pytest.approx(30.0)
    assert lag["time"] == pytest.approx(t[1])  # the left foot's touch-down
    assert "hip_yaw" not in out["saturated_in_stance"]
    assert out["vertical_force_delivered"] is None  # no weight given


def test_delivered_vertical_force_is_counted_tick_by_tick_over_loaded_stance():
    """Per stance tick: the QP's vertical foot force over the planned one, over the ticks
    planned at >= a quarter of the weight; median and 5th percentile."""
    from types import SimpleNamespace

    import numpy as np

    from loco_drake.experiments.run.metrics import stance_limit_metrics

    n = 21
    contact = np.zeros((n, 2))
    contact[1:, 0] = 1.0
    planned = np.full(n, 800.0)
    planned[1] = 100.0  # below a quarter of the 700 N weight: not counted
    delivered = np.linspace(400.0, 800.0, n)  # ratios 0.5 … 1.0 over the loaded ticks
    wrenches = np.zeros((n, 12))
    wrenches[:, 5] = 0.6 * delivered
    wrenches[:, 11] = 0.4 * delivered
    log = SimpleNamespace(t=np.arange(n) * 0.002, contact_state=contact,
                          actuation=np.zeros((n, 1)), foot_wrenches=wrenches,
                          com_force_desired=np.column_stack([np.zeros((n, 2)), planned]),
                          soles=np.zeros((n, 2, 3)), foot_references=np.zeros((n, 38)))
    out = stance_limit_metrics(log, ["left_knee"], [200.0], 1.0, {}, weight=700.0)
    ratios = delivered[2:] / 800.0
    assert out["vertical_force_delivered"]["ticks"] == n - 2
    assert out["vertical_force_delivered"]["median"] == pytest.approx(np.median(ratios))
    assert out["vertical_force_delivered"]["p5"] == pytest.approx(np.percentile(ratios, 5))
    assert 0.5 < out["vertical_force_delivered"]["p5"] < out["vertical_force_delivered"]["median"]


def test_position_limit_metrics_split_each_joint_by_its_own_foot_phase():
    """A leg joint within the margin of either position limit counts as at the limit; the
    left joints are split by the left foot's contact, the right ones by the right foot's,
    and a role the robot does not name is left out."""
    from types import SimpleNamespace

    import numpy as np

    from loco_drake.experiments.run.metrics import POSITION_LIMIT_MARGIN, position_limit_metrics

    roles = {"left_hip_yaw": "l_yaw", "right_hip_yaw": "r_yaw", "left_knee": "l_knee"}
    robot = SimpleNamespace(side_joint=lambda side, role: roles.get(f"{side}_{role}"))
    names = ["l_yaw", "r_yaw", "l_knee"]
    q_index = np.array([7, 9, 8])
    lower = np.array([-0.4, -0.7, 0.0])
    upper = np.array([0.7, 0.4, 2.4])
    inside = 0.5 * POSITION_LIMIT_MARGIN
    state = np.zeros((5, 10))
    state[:, 7] = [-0.4 + inside, 0.0, 0.7, 0.1, -0.4]  # left hip yaw: at a limit in 0, 2, 4
    state[:, 9] = [0.0, 0.4 - inside, 0.0, 0.0, -0.7 + 3 * POSITION_LIMIT_MARGIN]  # right: 1
    state[:, 8] = [0.5, inside, 2.4, 0.5, 0.5]  # left knee: at a limit in 1 and 2
    contact = np.array([[1, 0], [1, 0], [0, 1], [0, 1], [0, 1]], dtype=float)
    t = np.arange(5) * 0.002
    log = SimpleNamespace(t=t, state=state, contact_state=contact)
    out = position_limit_metrics(log, robot, names, q_index, lower, upper, t_end=1.0)
    assert set(out) == {"hip_yaw", "knee"}
    # hip yaw: left in stance at ticks 0, 1 (0 at the limit), in swing at 2, 3, 4 (2 and 4);
    # right in swing at 0, 1 (1 at the limit), in stance at 2, 3, 4 (none)
    assert out["hip_yaw"]["stance"] == pytest.approx(1 / 5)
    assert out["hip_yaw"]["swing"] == pytest.approx(3 / 5)
    assert out["knee"] == {"stance": pytest.approx(1 / 2), "swing": pytest.approx(1 / 3)}
    # only the ticks up to t_end count
    early = position_limit_metrics(log, robot, names, q_index, lower, upper, t_end=t[1])
    assert early["hip_yaw"]["stance"] == pytest.approx(1 / 2)
    assert early["hip_yaw"]["swing"] == pytest.approx(1 / 2)


def test_torque_limits_off_lifts_every_actuated_joint():
    """torque_limits: off gives every actuated joint of the model the unlimited torque,
    also the joints the robot's YAML gives no limit (a model actuated with all_joints)."""
    import dataclasses

    from loco_drake.experiments.run.scenario import UNLIMITED_TORQUE
    from loco_drake.robots.config import load_robot_config
    from loco_drake.robots.model import model_actuated_joints

    scenario = RUN.make_config("flat")
    robot = scenario.robot_config()
    bundled = load_robot_config("loco_humanoid")
    assert set(robot.torque_limits) == set(model_actuated_joints(bundled))
    assert set(robot.torque_limits.values()) == {UNLIMITED_TORQUE}
    limited = dataclasses.replace(scenario, torque_limits="model").robot_config()
    assert limited.torque_limits == load_robot_config("loco_humanoid").torque_limits


def test_velocity_limits_off_lifts_every_actuated_joint():
    """velocity_limits: off (the thesis' 5 m/s run) gives every actuated joint the
    unlimited speed and keeps the position limits; "model" keeps the model's."""
    import dataclasses

    from loco_drake.experiments.run.scenario import UNLIMITED_VELOCITY
    from loco_drake.robots.config import load_robot_config
    from loco_drake.robots.model import model_actuated_joints

    scenario = RUN.make_config("flat")
    assert scenario.velocity_limits == "model" and scenario.robot_config().velocity_limits == {}
    robot = dataclasses.replace(scenario, velocity_limits="off").robot_config()
    assert set(robot.velocity_limits) == set(model_actuated_joints(
        load_robot_config("loco_humanoid")))
    assert set(robot.velocity_limits.values()) == {UNLIMITED_VELOCITY}
    with pytest.raises(ConfigError, match="velocity_limits"):
        dataclasses.replace(scenario, velocity_limits="none")


@pytest.mark.slow
def test_fast_preset_holds_its_speed_for_ten_seconds():
    """`fast` (3 m/s, f_flight 0.6, straight legs at touch-down, the joint speed limits off
    as in the thesis' 5 m/s run, a compliant stance foot and a light swinging-leg posture in
    the QP) runs its 10 s without a fall, at its speed within 5 % and with real flights; so
    does `fast --speed 4.25` (the fastest speed that held in every variant of ramp and step
    width tried, in both controller modes)."""
    scenario = RUN.make_config("fast")
    assert scenario.velocity_limits == "off" and scenario.duration == 10.0
    flat = RUN.make_config("flat").wbc
    assert scenario.wbc.stance_foot_weight < flat.stance_foot_weight
    assert scenario.wbc.swing_leg_posture_scale < flat.swing_leg_posture_scale == 1.0
    for speed in (3.0, 4.25):
        run = RUN.with_overrides(scenario, joystick={"speed": speed})
        metrics = run_experiment(RUN, run, html=False, progress=False).metrics
        assert metrics["fell"] is False, speed
        assert metrics["speed_steady_mps"] == pytest.approx(speed, rel=0.05)
        assert metrics["flight_fraction"] > 0.4


def test_stance_point_ankle_moves_the_point_foot_below_the_ankle():
    """planner.stance_point: ankle makes the BID point foot the foot body's origin
    projected onto the sole (0.05 m behind the bundled humanoid's sole centre), while the
    sole references sent to the QP stay the sole frames' own positions; "sole" keeps the
    sole origin. An unknown choice is a ConfigError naming the field."""
    import numpy as np

    from loco_drake.experiments.run.diagram import stance_point_in_sole

    for choice in ("sole", "ankle"):
        scenario = RUN.make_config("flat", planner={"stance_point": choice})
        built = MakeRunningDiagram(scenario)
        plant, instance, robot = built.plant, built.robot_instance, built.robot_config
        root = built.diagram.CreateDefaultContext()
        plant_context = plant.GetMyContextFromRoot(root)
        planner = built.planner
        context = planner.GetMyContextFromRoot(root)
        offset = stance_point_in_sole(plant, instance, robot, choice)
        expected = [0.0, 0.0, 0.0] if choice == "sole" else [-0.05, 0.0, 0.0]
        np.testing.assert_allclose(offset, [expected, expected], atol=1e-12)
        feet = planner.memory(context).feet
        references = planner.GetOutputPort("foot_references").Eval(context).reshape(2, 19)
        for k, (frame_name, body_name) in enumerate(zip(
                robot.sole_frames, (robot.left_foot_body, robot.right_foot_body))):
            X_WS = plant.GetFrameByName(frame_name, instance).CalcPoseInWorld(plant_context)
            ankle = plant.GetBodyByName(body_name, instance).EvalPoseInWorld(
                plant_context).translation()
            # the point foot: below the foot body's origin, in the sole plane
            point = X_WS.translation() + X_WS.rotation().matrix() @ offset[k]
            np.testing.assert_allclose(feet[k].position, point, atol=1e-9)
            if choice == "ankle":
                np.testing.assert_allclose(point[:2], ankle[:2], atol=1e-9)
            np.testing.assert_allclose(references[k, 0:3], X_WS.translation(), atol=1e-9)
    with pytest.raises(ConfigError, match="planner.stance_point"):
        RUN.make_config("flat", planner={"stance_point": "heel"})


def test_frame_points_of_points_fixed_in_frames_match_drake():
    """``frame_points`` with one point per frame gives the world position and velocity of
    each point as Drake's frame pose and spatial velocity shifted to it do (1e-12)."""
    import numpy as np
    from pydrake.multibody.plant import MultibodyPlant

    from loco_drake.robots.config import load_robot_config
    from loco_drake.robots.model import AddHumanoid
    from loco_drake.tools.com_kinematics import CenterOfMassKinematics

    config = load_robot_config("loco_humanoid")
    plant = MultibodyPlant(0.0)
    instance = AddHumanoid(plant, config)
    plant.Finalize()
    frames = [plant.GetFrameByName(name, instance) for name in config.sole_frames]
    offsets = np.array([[-0.05, 0.01, 0.002], [0.03, -0.02, 0.0]])
    points = CenterOfMassKinematics(plant, instance).frame_points(plant, frames, offsets)
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(4)
    for _ in range(10):
        q = plant.GetPositions(context, instance)
        q[:4] = rng.normal(size=4)
        q[:4] /= np.linalg.norm(q[:4])
        q[4:] = q[4:] + rng.uniform(-0.5, 0.5, size=q.size - 4)
        v = rng.normal(size=plant.num_velocities(instance))
        plant.SetPositions(context, instance, q)
        plant.SetVelocities(context, instance, v)
        positions, velocities = points(np.concatenate([q, v]))
        for k, frame in enumerate(frames):
            X_WF = frame.CalcPoseInWorld(context)
            np.testing.assert_allclose(positions[k], X_WF.multiply(offsets[k]), atol=1e-12)
            shifted = frame.CalcSpatialVelocityInWorld(context).Shift(
                X_WF.rotation().multiply(offsets[k]))
            np.testing.assert_allclose(velocities[k], shifted.translational(), atol=1e-12)
    with pytest.raises(ConfigError, match="points has shape"):
        CenterOfMassKinematics(plant, instance).frame_points(plant, frames, offsets[:1])


def test_torque_limits_model_runs_the_torque_limited_gait():
    """With torque_limits: model the gait design is torque_limited_gait (short, low flights,
    straight legs at touch-down); with them off it is gait. Both are validated."""
    off = RUN.make_config("flat")
    limited = RUN.make_config("flat", torque_limits="model")
    assert off.active_gait is off.gait
    assert limited.active_gait is limited.torque_limited_gait
    assert limited.torque_limited_gait.flight_fraction < off.gait.flight_fraction
    robot = limited.robot_config()
    _, gait_off = off.gait_design(robot)
    _, gait_limited = limited.gait_design(robot)
    # lower flights: a slower touch-down (v = sqrt(2 g Δz_apex)) and a shorter flight
    assert gait_limited.flight_time < gait_off.flight_time
    assert gait_limited.apex_height - gait_limited.touchdown_height == pytest.approx(
        limited.torque_limited_gait.apex_above_touchdown)
    with pytest.raises(ConfigError, match="flight_fraction"):
        RUN.make_config("flat", torque_limits="model",
                        torque_limited_gait={"flight_fraction": 1.5})


@pytest.mark.slow
def test_flat_at_two_metres_per_second_holds_within_the_torque_limits():
    """`run --torque-limits model --speed 2` (flat, 10 s): no fall, the speed within 5 %,
    a flight fraction of at least 0.3, and a median delivered-over-planned vertical stance
    force of at least 0.9."""
    scenario = RUN.make_config("flat", torque_limits="model", joystick={"speed": 2.0})
    assert scenario.duration == 10.0
    metrics = run_experiment(RUN, scenario, html=False, progress=False).metrics
    assert metrics["fell"] is False
    assert metrics["speed_steady_mps"] == pytest.approx(2.0, rel=0.05)
    assert metrics["flight_fraction"] >= 0.3
    assert metrics["torque_ratio_max"] <= 1.0 + 1e-9
    assert metrics["stance_limits"]["vertical_force_delivered"]["median"] >= 0.9


def test_stance_points_from_drake_match_the_compiled_ones():
    """The running planner's Drake fallback (for joints the compiled kinematics do not
    cover) measures the same stance points and velocities as the compiled frame points."""
    import numpy as np

    built = MakeRunningDiagram(RUN.make_config("flat", planner={"stance_point": "ankle"}))
    planner, plant = built.planner, built.plant
    root = built.diagram.CreateDefaultContext()
    x = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(root), built.robot_instance)
    x[plant.num_positions(built.robot_instance):] = np.linspace(
        -0.5, 0.5, plant.num_velocities(built.robot_instance))
    plant.SetPositionsAndVelocities(plant.GetMyMutableContextFromRoot(root),
                                    built.robot_instance, x)
    context = planner.GetMyContextFromRoot(root)
    compiled = planner._measured_soles(context, velocities=True)
    planner._sole_points, planner._scratch = None, plant.CreateDefaultContext()
    drake = planner._measured_soles(context, velocities=True)
    for a, b in zip(compiled, drake):
        np.testing.assert_allclose(a, b, atol=1e-12)
    assert np.linalg.norm(compiled[1]) > 0.01  # moving feet: the shift is exercised
