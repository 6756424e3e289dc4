"""The whole-body QP tick in a second process, overlapping the simulation step.

:class:`RemoteWholeBodyControl` runs a :class:`~loco_drake.wbc.controller.WholeBodyControl`
(its own model, QP and solver) in a worker process started with ``spawn``.  The caller
``submit``\\ s one tick's :class:`~loco_drake.wbc.inputs.ControllerInputs` and later ``collect``\\ s its :class:`WbcSolution`; in between
the worker computes on the other CPU core while the caller goes on (e.g. steps the plant).
Data cross in two shared-memory arrays; two semaphores hand the tick over and back.  After
each answer the worker polls for the next tick for :data:`POLL_S` before it blocks: in a
running simulation the next tick comes within that time, so the caller's hand-over wakes no
sleeping process (measured on a 2-core machine: a hand-over of 10.5 µs became 3.8 µs, a
collection 7.8 µs became 2.6 µs), at the price of the worker's core staying busy while the
simulation runs.

Used by :class:`~loco_drake.systems.whole_body_controller.WholeBodyController` with
``pipelined=True``: the torques stored at tick ``k`` are then those of the state of tick
``k - 1`` (one tick more latency than the synchronous controller, whose torques are applied
from the next plant step).

The worker needs only this package: it is started without importing the caller's main
module again (``spawn`` would otherwise run a script's top level a second time), so a
script needs no ``if __name__ == "__main__":`` guard to use it.

A failure inside the worker (e.g. a NaN reference) is re-raised by ``collect`` with the
worker's message.  The worker stops on :meth:`close`, when this object is garbage
collected, with the parent process (it is a daemon), and after :data:`IDLE_EXIT_S` without
a tick: a simulation that is no longer advanced (its diagram may outlive it, kept by its
systems' callbacks) does not keep a process; the next tick starts a new worker, which
begins without the last one's warm start.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import sys
import time
import traceback
import weakref

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.robots.config import RobotConfig
from loco_drake.tools.validation import check_positive
from loco_drake.wbc.config import WbcConfig
from loco_drake.wbc.controller import (
    FOOT_REFERENCE_SIZE,
    TASK_RESIDUALS,
    TORSO_REFERENCE_SIZE,
    WbcSolution,
    WholeBodyControl,
)
from loco_drake.wbc.inputs import ControllerInputs

#: Seconds to wait for the worker to start (imports, model, compiled kernels) or answer.
START_TIMEOUT_S = 120.0
TICK_TIMEOUT_S = 60.0
#: Seconds without a tick after which the worker exits (a later tick starts a new one).
IDLE_EXIT_S = 10.0
#: Seconds the worker polls for the next tick after an answer before it blocks: within a
#: running simulation the next tick comes sooner, and the caller's hand-over then costs no
#: wake-up (a semaphore post with no process waiting on it stays in user space).
POLL_S = 0.005


#: Entries of the ``flags`` input block: which optional input was given, and the stop request.
_HAS_FEET, _HAS_TORSO, _HAS_MOMENTUM, _STOP = range(4)


class _Layout:
    """Offsets of the input and output blocks in the shared arrays; the inputs are the
    fields of :class:`ControllerInputs` in their order, then the flags."""

    def __init__(self, num_positions: int, num_velocities: int, num_actuators: int,
                 num_forces: int) -> None:
        sizes_in = [("q", num_positions), ("v", num_velocities), ("contact", 2),
                    ("com_force", 3), ("foot_references", 2 * FOOT_REFERENCE_SIZE),
                    ("torso_reference", TORSO_REFERENCE_SIZE),
                    ("angular_momentum_reference", 3), ("flags", 4)]
        sizes_out = [("torques", num_actuators), ("forces", num_forces), ("wrenches", 12),
                     ("residuals", len(TASK_RESIDUALS)),
                     ("info", 4),  # success, solve time, tick time, error
                     ("idle", 1)]  # 1: the worker exits (or has exited) for idleness
        self.inputs, self.num_in = self._offsets(sizes_in)
        self.outputs, self.num_out = self._offsets(sizes_out)

    @staticmethod
    def _offsets(sizes):
        out, k = {}, 0
        for name, n in sizes:
            out[name] = slice(k, k + n)
            k += n
        return out, k


def _serve(robot, config, shared_in, shared_out, request, done, errors,
           idle_exit_s: float = IDLE_EXIT_S) -> None:
    """Worker loop: wait for a tick, compute it, answer (runs in the worker process); exit
    after ``idle_exit_s`` [s] without a tick, flagging it in the ``idle`` output first."""
    try:
        kernel = WholeBodyControl(robot, config)
        m = kernel.model
        lay = _Layout(m.num_positions, m.num_velocities, m.num_actuators,
                      kernel.layout.num_forces)
        x_in = np.frombuffer(shared_in, dtype=np.float64)
        x_out = np.frombuffer(shared_out, dtype=np.float64)
        # Warm up the compiled kernels on the nominal state before reporting ready.
        kernel.compute(ControllerInputs(m.q_nominal, np.zeros(m.num_velocities), (1, 1),
                                        [0.0, 0.0, m.mass * m.gravity]))
        kernel.reset_statistics()
    except Exception:  # noqa: BLE001 (reported to the parent)
        errors.put(traceback.format_exc(limit=4))
        done.release()
        return
    done.release()  # ready
    I, O = lay.inputs, lay.outputs
    idle = O["idle"].start
    parent = os.getppid()
    while True:
        last = time.monotonic()
        while not (_poll(request, POLL_S) or request.acquire(timeout=min(1.0, idle_exit_s))):
            if os.getppid() != parent:  # orphaned (the parent was killed): stop
                return
            if time.monotonic() - last >= idle_exit_s:
                x_out[idle] = 1.0  # the parent restarts a worker from here on
                if not request.acquire(block=False):
                    return
                x_out[idle] = 0.0  # a tick came in meanwhile: serve it
                break
        data = x_in.copy()
        flags = data[I["flags"]]
        if flags[_STOP] > 0.0:
            return
        try:
            sol = kernel.compute(ControllerInputs(
                data[I["q"]], data[I["v"]], data[I["contact"]] > 0.5, data[I["com_force"]],
                data[I["foot_references"]].reshape(2, FOOT_REFERENCE_SIZE)
                if flags[_HAS_FEET] > 0.0 else None,
                data[I["torso_reference"]] if flags[_HAS_TORSO] > 0.0 else None,
                data[I["angular_momentum_reference"]] if flags[_HAS_MOMENTUM] > 0.0 else None))
        except Exception:  # noqa: BLE001 (re-raised by the parent)
            errors.put(traceback.format_exc(limit=4))
            x_out[O["info"]] = (0.0, 0.0, 0.0, 1.0)
            done.release()
            continue
        x_out[O["torques"]] = sol.torques
        x_out[O["forces"]] = sol.forces
        x_out[O["wrenches"]] = sol.foot_wrenches.ravel()
        x_out[O["residuals"]] = sol.task_residuals
        x_out[O["info"]] = (1.0 if sol.success else 0.0, sol.solve_time_s, sol.tick_time_s, 0.0)
        done.release()


def _poll(semaphore, seconds: float) -> bool:
    """Take ``semaphore`` if it is released within ``seconds`` [s], polling it (yielding
    the CPU between tries) instead of blocking on it."""
    deadline = time.perf_counter() + seconds
    while not semaphore.acquire(block=False):
        if time.perf_counter() > deadline:
            return False
        os.sched_yield()
    return True


def usable_cores() -> int:
    """CPU cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def resolve_pipelined(pipelined: bool | None) -> bool:
    """The controller mode of a scenario's ``pipelined_controller``: as given, or (None)
    pipelined where this process has 2 or more CPU cores, synchronous otherwise."""
    return usable_cores() >= 2 if pipelined is None else bool(pipelined)


@contextlib.contextmanager
def _main_module_hidden():
    """Within the block, ``spawn`` does not import ``__main__`` in the child: its start-up
    data name the main module by ``__spec__`` or ``__file__``, both hidden here (and put
    back after).  The worker's target and arguments live in this package."""
    main = sys.modules.get("__main__")
    saved = {name: getattr(main, name) for name in ("__spec__", "__file__")
             if main is not None and hasattr(main, name)}
    try:
        if "__spec__" in saved:
            main.__spec__ = None
        if "__file__" in saved:
            del main.__file__
        yield
    finally:
        for name, value in saved.items():
            setattr(main, name, value)


def _stop(process, shared_in, request, stop_index) -> None:
    """Ask the worker to stop and wait briefly; terminate it if it does not."""
    if process.is_alive():
        np.frombuffer(shared_in, dtype=np.float64)[stop_index] = 1.0
        request.release()
        process.join(timeout=5.0)
    if process.is_alive():
        process.terminate()


class RemoteWholeBodyControl:
    """A :class:`WholeBodyControl` computed in a worker process (see the module docstring).

    Args:
        robot, config: as for :class:`WholeBodyControl` (both are sent to the worker).
        idle_exit_s: [s] the worker exits after this long without a tick; the next tick
            starts a new one (counted in ``restarts``).

    Attributes:
        local: A :class:`WholeBodyControl` in this process for the model data (names,
            sizes, limits) and the statistics: every collected tick appends its solve and
            tick times and counts its solve/failure there, so metrics read it as usual.

    The worker starts with the first tick (a diagram that is built but never simulated
    starts no process).

    Raises:
        ConfigError: invalid robot/config (checked here, before any worker starts); a
            worker that failed to start (at the first tick).
    """

    def __init__(self, robot: RobotConfig, config: WbcConfig | None = None,
                 idle_exit_s: float = IDLE_EXIT_S) -> None:
        config = config if config is not None else WbcConfig()
        self.idle_exit_s = check_positive("idle_exit_s", idle_exit_s)
        #: Workers started again after an exit for idleness.
        self.restarts = 0
        self.local = local = WholeBodyControl(robot, config)
        m = local.model
        self._lay = lay = _Layout(m.num_positions, m.num_velocities, m.num_actuators,
                                  local.layout.num_forces)
        ctx = mp.get_context("spawn")
        self._shared_in = ctx.RawArray("d", lay.num_in)
        self._shared_out = ctx.RawArray("d", lay.num_out)
        self._in = np.frombuffer(self._shared_in, dtype=np.float64)
        self._out = np.frombuffer(self._shared_out, dtype=np.float64)
        I = lay.inputs
        self._q, self._v, self._contact, self._com_force, self._torso, self._momentum = (
            self._in[I[name]] for name in ("q", "v", "contact", "com_force", "torso_reference",
                                           "angular_momentum_reference"))
        self._state = self._in[I["q"].start:I["v"].stop]  # [q; v]: adjacent blocks
        self._feet_rows = self._in[I["foot_references"]]  # both feet's rows, (38,)
        self._flags = self._in[I["flags"]]
        self._info = lay.outputs["info"]
        self._torques = self._out[lay.outputs["torques"]]
        self._wrenches = self._out[lay.outputs["wrenches"]]
        self._residuals = self._out[lay.outputs["residuals"]]
        self._idle = lay.outputs["idle"].start
        self._ctx, self._args = ctx, (robot, config)
        self._finalizer = None
        self._process = None  # started by the first tick
        self.pending = False

    def _start(self) -> None:
        """Start a worker and wait until it is ready (raises ConfigError if it fails)."""
        ctx, lay = self._ctx, self._lay
        self._out[self._idle] = 0.0
        self._request, self._done = ctx.Semaphore(0), ctx.Semaphore(0)
        self._errors = ctx.SimpleQueue()
        self._process = ctx.Process(
            target=_serve, name="loco-drake-wbc", daemon=True,
            args=(*self._args, self._shared_in, self._shared_out, self._request, self._done,
                  self._errors, self.idle_exit_s))
        with _main_module_hidden():
            self._process.start()
        if self._finalizer is not None:
            self._finalizer.detach()
        self._finalizer = weakref.finalize(
            self, _stop, self._process, self._shared_in, self._request,
            lay.inputs["flags"].start + _STOP)
        started = self._wait_done(START_TIMEOUT_S)
        if not started or not self._errors.empty():
            if not self._errors.empty():
                message = self._errors.get().strip().splitlines()[-1]
            elif not self._process.is_alive():
                message = (f"the worker process exited with code {self._process.exitcode} "
                           "while starting")
            else:
                message = f"no answer within {START_TIMEOUT_S:g} s"
            self.close()
            raise ConfigError(f"the whole-body controller worker did not start: {message}")

    def _exited_idle(self) -> bool:
        """True once the worker has flagged its exit for idleness (it then exits, if it has
        not yet)."""
        return self._out[self._idle] > 0.0

    def _restart(self) -> None:
        """Replace a worker that exited for idleness."""
        self._process.join(timeout=5.0)
        if self._process.is_alive():
            self._process.terminate()
        self.restarts += 1
        self._start()

    def submit(self, inputs: ControllerInputs) -> None:
        """Hand one tick's inputs (as for :meth:`WholeBodyControl.compute`) to the worker.

        Each array is written into the shared array once (views of the shared array, made
        at construction, are filled in place).

        Raises:
            ConfigError: an input whose shape does not fit its block (named)."""
        contact = inputs.contact
        feet = inputs.foot_references
        self._write((("q", self._q, inputs.q), ("v", self._v, inputs.v)),
                    (1.0 if contact[0] else 0.0, 1.0 if contact[1] else 0.0),
                    inputs.com_force, None if feet is None else np.reshape(feet, -1),
                    inputs.torso_reference, inputs.angular_momentum_reference)

    def submit_ports(self, state, contact, com_force, foot_references=None,
                     torso_reference=None, angular_momentum_reference=None) -> None:
        """:meth:`submit` of a tick given as a Drake system's port values: ``state`` the
        plant's ``[q; v]``, ``contact`` (2) the contact flags as numbers (> 0.5: in
        contact), ``foot_references`` the (38,) row vector of both feet; the optional ones
        None when not given.  Each value is written into the shared array once, without
        building :class:`ControllerInputs` (the controller system's per-tick path).

        Raises:
            ConfigError: a value whose shape does not fit its block (named)."""
        self._write((("state [q; v]", self._state, state),), contact, com_force,
                    foot_references, torso_reference, angular_momentum_reference)

    def _write(self, state_blocks, contact, com_force, foot_rows, torso, momentum) -> None:
        """Write one tick into the shared array (``state_blocks``: ``(name, view, value)``
        of the state; ``foot_rows`` (38,) or None) and hand it to the worker."""
        if self.pending:
            raise RuntimeError("submit() called twice without collect()")
        flags = self._flags
        try:
            for _name, view, value in state_blocks:
                view[:] = value
            self._contact[:] = contact
            self._com_force[:] = com_force
            if foot_rows is not None:
                self._feet_rows[:] = foot_rows
            if torso is not None:
                self._torso[:] = torso
            if momentum is not None:
                self._momentum[:] = momentum
        except ValueError as exc:  # numpy: a value does not fit its block
            blocks = (*state_blocks, ("contact", self._contact, contact),
                      ("com_force", self._com_force, com_force),
                      ("foot_references", self._feet_rows, foot_rows),
                      ("torso_reference", self._torso, torso),
                      ("angular_momentum_reference", self._momentum, momentum))
            misfit = next((b for b in blocks
                           if b[2] is not None and np.shape(b[2]) != b[1].shape), None)
            if misfit is None:  # e.g. a non-numeric value
                raise ConfigError(f"a controller input is not numeric: {exc}") from exc
            name, view, value = misfit
            raise ConfigError(f"{name} has shape {np.shape(value)}, expected {view.shape} "
                              "(the worker's input block)") from exc
        flags[_HAS_FEET] = 0.0 if foot_rows is None else 1.0
        flags[_HAS_TORSO] = 0.0 if torso is None else 1.0
        flags[_HAS_MOMENTUM] = 0.0 if momentum is None else 1.0
        flags[_STOP] = 0.0
        self._hand_over()

    def _hand_over(self) -> None:
        """Start the worker if needed and hand it the tick written into the shared array."""
        if self._process is None:
            self._start()
        elif self._exited_idle():
            self._restart()
        self._request.release()
        self.pending = True

    def collect(self) -> WbcSolution:
        """Wait for the submitted tick and return its solution (counted in ``local``)."""
        torques, wrenches, success, solve_time, tick_time, residuals = self.collect_views()
        O = self._lay.outputs
        return WbcSolution(torques.copy(), self._out[O["forces"]].copy(), success,
                           int(success), solve_time, tick_time, wrenches.reshape(2, 6).copy(),
                           residuals.copy())

    def collect_views(self) -> tuple:
        """:meth:`collect` without building the solution: ``(torques, foot_wrenches (12),
        success, solve_time_s, tick_time_s, task_residuals)``, the three arrays views of the
        shared array that the next tick overwrites (copy them before the next
        :meth:`submit`)."""
        if not self.pending:
            raise RuntimeError("collect() called without submit()")
        answered = self._wait_done(TICK_TIMEOUT_S)
        if not answered and self._exited_idle():  # it left just as the tick was handed over
            self._restart()
            self._request.release()  # the inputs are still in the shared array
            answered = self._wait_done(TICK_TIMEOUT_S)
        if not answered:
            raise RuntimeError("the whole-body controller worker did not answer (exit code "
                               f"{self._process.exitcode})")
        self.pending = False
        success, solve_time, tick_time, error = self._out[self._info].tolist()
        if error > 0.0:
            raise ConfigError(self._errors.get().strip().splitlines()[-1])
        local = self.local
        local.solves += 1
        success = success > 0.0
        if not success:
            local.failures += 1
        local.solve_times.append(solve_time)
        local.tick_times.append(tick_time)
        return self._torques, self._wrenches, success, solve_time, tick_time, self._residuals

    def _wait_done(self, timeout_s: float) -> bool:
        """Wait for the worker's answer; False if it died or ``timeout_s`` [s] passed."""
        deadline = time.monotonic() + timeout_s
        while not self._done.acquire(timeout=0.1):  # an answer already there returns at once
            if not self._process.is_alive() or time.monotonic() > deadline:
                return False
        return True

    def compute(self, inputs: ControllerInputs) -> WbcSolution:
        """Synchronous tick: :meth:`submit` then :meth:`collect`."""
        self.submit(inputs)
        return self.collect()

    def close(self) -> None:
        """Stop the worker (idempotent)."""
        if self._finalizer is not None:
            self._finalizer()
