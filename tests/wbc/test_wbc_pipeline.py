"""The whole-body QP in a worker process: same solution, errors surfaced, pipelined system."""

import numpy as np
import pytest
from wbc_helpers import perturbed_state, weight_force

from loco_drake.errors import ConfigError
from loco_drake.wbc.config import WbcConfig
from loco_drake.wbc.controller import WholeBodyControl
from loco_drake.wbc.inputs import ControllerInputs
from loco_drake.wbc.pipeline import RemoteWholeBodyControl


@pytest.fixture(scope="module")
def remote(robot):
    worker = RemoteWholeBodyControl(robot, WbcConfig())
    yield worker
    worker.close()


def test_worker_solution_equals_the_local_one(robot, remote):
    """For seeded states and contact combinations the worker returns the torques, forces,
    wrenches and task residuals of a local controller fed the same ticks in the same order,
    and counts each tick in ``remote.local``."""
    local = WholeBodyControl(robot, WbcConfig())
    rng = np.random.default_rng(7)
    solves = remote.local.solves
    for contact in ((1, 1), (1, 0), (0, 1), (1, 1)):
        q, v = perturbed_state(local, rng)
        F = weight_force(local) + rng.normal(0.0, 20.0, 3)
        a = local.compute(ControllerInputs(q, v, contact, F))
        remote.submit(ControllerInputs(q, v, contact, F))
        b = remote.collect()
        assert b.success and a.success
        np.testing.assert_allclose(b.torques, a.torques, atol=1e-9)
        np.testing.assert_allclose(b.forces, a.forces, atol=1e-9)
        np.testing.assert_allclose(b.foot_wrenches, a.foot_wrenches, atol=1e-9)
        np.testing.assert_allclose(b.task_residuals, a.task_residuals, atol=1e-9)
    assert remote.local.solves == solves + 4
    assert len(remote.local.tick_times) >= 4


def test_port_values_hand_over_the_same_tick(robot, remote):
    """``submit_ports`` (the system's per-tick path: ``[q; v]``, numeric contact flags, the
    38-float foot rows) solves the tick :class:`ControllerInputs` describes, with and
    without each optional reference, a stale reference of the previous tick not leaking
    into one that leaves it out."""
    local = WholeBodyControl(robot, WbcConfig())
    m = local.model
    rng = np.random.default_rng(11)
    q, v = perturbed_state(local, rng)
    feet = np.array([np.r_[m.sole_positions[k] + [0.0, 0.0, 0.05], m.sole_quaternions[k],
                           np.zeros(12)] for k in range(2)])
    torso = np.array([np.cos(0.05), 0.0, 0.0, np.sin(0.05), 0.0, 0.0, 0.1])
    momentum = np.array([0.5, -0.3, 0.2])
    F = weight_force(local) + rng.normal(0.0, 20.0, 3)
    for contact, refs in (((1, 0), (feet, torso, momentum)), ((0, 1), (feet, None, None)),
                          ((1, 1), (None, None, None)), ((1, 0), (None, torso, momentum))):
        a = local.compute(ControllerInputs(q, v, contact, F, *refs))
        flat_feet = None if refs[0] is None else refs[0].ravel()
        remote.submit_ports(np.r_[q, v], np.array(contact, dtype=float), F, flat_feet,
                            refs[1], refs[2])
        b = remote.collect()
        assert a.success and b.success
        np.testing.assert_allclose(b.torques, a.torques, atol=1e-9)
        np.testing.assert_allclose(b.forces, a.forces, atol=1e-9)


def test_worker_error_is_raised_with_its_message(remote):
    m = remote.local.model
    with pytest.raises(ConfigError, match="com_force_desired"):
        remote.compute(ControllerInputs(m.q_nominal, np.zeros(m.num_velocities), (1, 1),
                                        [0.0, np.nan, 700.0]))
    # the worker goes on serving after an error
    sol = remote.compute(ControllerInputs(m.q_nominal, np.zeros(m.num_velocities), (1, 1),
                                          [0.0, 0.0, m.mass * m.gravity]))
    assert sol.success


def test_submit_and_collect_must_alternate(remote):
    m = remote.local.model
    with pytest.raises(RuntimeError, match="without submit"):
        remote.collect()
    nominal = ControllerInputs(m.q_nominal, np.zeros(m.num_velocities), (1, 1), [0.0, 0.0, 690.0])
    remote.submit(nominal)
    with pytest.raises(RuntimeError, match="twice"):
        remote.submit(nominal)
    remote.collect()


def test_pipelined_stand_holds_the_robot_one_tick_behind():
    """A 1 s stand with the pipelined controller: no QP failure, CoM within 1 cm of its
    reference; the torques collected at each update answer the inputs handed over at the
    update before (checked against a synchronous kernel), and the controller's state holds
    the last collected torques."""
    from pydrake.systems.analysis import Simulator

    from loco_drake.experiments.stand.diagram import MakeStandDiagram
    from loco_drake.experiments.stand.scenario import StandScenario

    built = MakeStandDiagram(StandScenario(duration=1.0, pipelined_controller=True))
    controller = built.controller
    remote = controller._remote
    submitted, collected = [], []
    submit, submit_ports, collect = remote.submit, remote.submit_ports, remote.collect_views
    nq = controller.kernel.model.num_positions

    def recording_submit(inputs):
        submitted.append(ControllerInputs(np.array(inputs.q), np.array(inputs.v),
                                          tuple(bool(c) for c in inputs.contact),
                                          np.array(inputs.com_force)))
        submit(inputs)

    def recording_submit_ports(state, contact, com_force, *references):
        assert all(r is None for r in references)  # the stand sets none of them
        submitted.append(ControllerInputs(np.array(state[:nq]), np.array(state[nq:]),
                                          tuple(bool(c > 0.5) for c in contact),
                                          np.array(com_force)))
        submit_ports(state, contact, com_force, *references)

    def recording_collect():
        answer = collect()
        collected.append(answer[0].copy())
        return answer

    # the initialization's compute() and submit(), the updates' submit_ports() and
    # collect_views() go through these
    remote.submit, remote.submit_ports, remote.collect_views = (
        recording_submit, recording_submit_ports, recording_collect)
    simulator = Simulator(built.diagram)
    simulator.Initialize()
    simulator.AdvanceTo(1.0)
    ctx = simulator.get_context()
    assert controller.counts(ctx)[1] == 0
    assert len(submitted) == len(collected) + 1 >= 1001  # one tick still with the worker
    plant_ctx = built.plant.GetMyContextFromRoot(ctx)
    com = built.plant.CalcCenterOfMassPositionInWorld(plant_ctx, [built.robot_instance])
    assert np.linalg.norm(com - built.com_reference) < 0.01
    tau = controller.GetOutputPort("actuation").Eval(controller.GetMyContextFromRoot(ctx))
    np.testing.assert_allclose(tau, collected[-1], atol=1e-12)
    reference = WholeBodyControl(controller.kernel.robot, controller.kernel.config)
    # The initialization computes tick 0 synchronously and hands over its inputs again;
    # from then on the update that collects answer k hands over input k + 1.
    for k in range(40):
        expected = reference.compute(submitted[k]).torques
        np.testing.assert_allclose(collected[k], expected, atol=1e-6)


def test_a_script_without_a_main_guard_runs_the_pipelined_controller(tmp_path):
    """The worker is started without importing the caller's main module again, so a script
    whose top level builds and simulates a pipelined stand (no ``__main__`` guard) runs once
    and its worker answers every tick; the main module keeps its ``__file__``."""
    import subprocess
    import sys
    import textwrap

    script = tmp_path / "stand_script.py"
    marker = tmp_path / "runs.txt"
    script.write_text(textwrap.dedent(f"""
        import sys
        from pydrake.systems.analysis import Simulator
        from loco_drake.experiments.stand.diagram import MakeStandDiagram
        from loco_drake.experiments.stand.scenario import StandScenario
        with open({str(marker)!r}, "a") as f:
            f.write("top level\\n")
        built = MakeStandDiagram(StandScenario(duration=0.05, pipelined_controller=True))
        simulator = Simulator(built.diagram)
        simulator.Initialize()
        simulator.AdvanceTo(0.05)
        kernel = built.controller.kernel
        assert sys.modules["__main__"].__file__.endswith("stand_script.py")
        print("solves", kernel.solves, "failures", kernel.failures)
    """))
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          timeout=300, cwd=tmp_path, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    assert marker.read_text() == "top level\n"  # the worker did not run the script
    solves = int(done.stdout.split()[1])
    assert solves >= 50 and done.stdout.split()[3] == "0"


def test_an_idle_worker_exits_and_the_next_tick_starts_a_new_one(robot):
    """After ``idle_exit_s`` without a tick the worker process exits; the next tick starts
    a new worker transparently (counted in ``restarts``), which answers like a local
    controller; a tick handed over just as the worker left is answered by the new one."""

    local = WholeBodyControl(robot, WbcConfig())
    remote = RemoteWholeBodyControl(robot, WbcConfig(), idle_exit_s=0.3)
    try:
        rng = np.random.default_rng(3)
        q, v = perturbed_state(local, rng)
        inputs = ControllerInputs(q, v, (1, 1), weight_force(local))
        first = remote.compute(inputs)
        process = remote._process
        process.join(timeout=10.0)
        assert not process.is_alive() and process.exitcode == 0
        second = remote.compute(inputs)
        assert remote.restarts == 1 and remote._process.is_alive()
        np.testing.assert_allclose(second.torques, local.compute(inputs).torques, atol=1e-9)
        np.testing.assert_allclose(second.torques, first.torques, atol=1e-9)
        # the worker leaves after the check of the idle flag, before the tick is handed over
        remote._process.join(timeout=10.0)
        idle = remote._lay.outputs["idle"]
        remote._out[idle] = 0.0  # the flag as submit() read it, before the worker set it
        remote.submit(inputs)
        remote._out[idle] = 1.0  # as the worker left it
        np.testing.assert_allclose(remote.collect().torques, first.torques, atol=1e-9)
        assert remote.restarts == 2
    finally:
        remote.close()
    with pytest.raises(ConfigError, match="idle_exit_s"):
        RemoteWholeBodyControl(robot, WbcConfig(), idle_exit_s=0.0)


def test_a_value_that_does_not_fit_its_block_is_named(remote):
    """A port value of the wrong size is reported by name before anything reaches the
    worker, and the worker takes the next tick as usual."""
    m = remote.local.model
    x = np.r_[m.q_nominal, np.zeros(m.num_velocities)]
    weight = [0.0, 0.0, m.mass * m.gravity]
    with pytest.raises(ConfigError, match=r"foot_references has shape \(19,\), expected \(38,\)"):
        remote.submit_ports(x, (1.0, 0.0), weight, np.zeros(19))
    with pytest.raises(ConfigError, match=r"state \[q; v\] has shape"):
        remote.submit_ports(x[:-1], (1.0, 1.0), weight)
    with pytest.raises(ConfigError, match="com_force has shape"):
        remote.submit(ControllerInputs(m.q_nominal, np.zeros(m.num_velocities), (1, 1),
                                       [0.0, 700.0]))
    assert not remote.pending
    remote.submit_ports(x, (1.0, 1.0), weight)
    assert remote.collect().success


def test_the_worker_polls_for_a_tick_within_its_window_and_then_gives_up():
    """The worker's wait before it blocks: a semaphore released within the window is taken
    (once), one not released is left after the window has passed."""
    import multiprocessing as mp
    import threading
    import time

    from loco_drake.wbc.pipeline import _poll

    semaphore = mp.get_context("spawn").Semaphore(0)
    start = time.perf_counter()
    assert not _poll(semaphore, 0.01)
    assert time.perf_counter() - start >= 0.01
    timer = threading.Timer(0.002, semaphore.release)
    timer.start()
    assert _poll(semaphore, 5.0)
    timer.join()
    assert not semaphore.acquire(block=False)  # taken once, not left for the next tick
