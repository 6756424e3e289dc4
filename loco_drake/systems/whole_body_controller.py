"""Whole-body QP controller (chapter 4) as a discrete Drake system.

A thin shell around :class:`loco_drake.wbc.WholeBodyControl`: a periodic discrete update
(default 1 kHz) reads the ports, solves the QP and stores the torques and diagnostics in
discrete state; the outputs are read from that state (zero-order hold), so no output
depends directly on an input.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem

from loco_drake.robots.config import RobotConfig
from loco_drake.tools.validation import check_positive
from loco_drake.wbc.config import WbcConfig
from loco_drake.wbc.controller import (
    FOOT_REFERENCE_SIZE,
    NO_RESIDUAL,
    TASK_RESIDUALS,
    TORSO_REFERENCE_SIZE,
    WholeBodyControl,
)
from loco_drake.wbc.inputs import ControllerInputs

#: Contact flags of an unconnected ``contact_state`` input: both feet in contact.
_BOTH_IN_CONTACT = (1.0, 1.0)

#: Layout of the ``qp_diagnostics`` output / state group.
DIAGNOSTICS = ("success", "solve_time_s", "tick_time_s", "solves", "failures")


class WholeBodyController(LeafSystem):
    """Torque controller solving the whole-body QP (4.31) every ``period`` seconds.

    .. pydrake_system::

        name: WholeBodyController
        input_ports:
        - plant_state
        - com_force_desired
        - angular_momentum_reference (optional)
        - contact_state
        - foot_references (optional)
        - torso_reference (optional)
        output_ports:
        - actuation
        - qp_status
        - foot_wrenches
        - solve_time
        - qp_diagnostics
        - qp_task_residuals

    The optional inputs are checked for a value (connected or fixed) when the simulation is
    initialized.

    Inputs: ``plant_state`` ``[q; v]`` of the robot (its model instance's state);
    ``com_force_desired`` (3) desired external CoM force [N]; ``angular_momentum_reference``
    (3) [kg m²/s], zero when unconnected; ``contact_state`` (2) left/right in contact
    (> 0.5), both when unconnected; ``foot_references`` (2 x 19, see
    :func:`loco_drake.wbc.foot_reference`) for swing feet, unconnected: hold the current
    pose; ``torso_reference`` (7) ``[ζ wxyz; ω]``, unconnected: upright with the feet's yaw.

    Outputs: ``actuation`` (actuator order) [N m]; ``qp_status`` 1 if the last QP was
    optimal, 0 if the fallback torques are held; ``foot_wrenches`` (12) ``[τ; F]`` of the
    left and right foot about their sole origins (world) [N m, N]; ``solve_time`` [s] of
    the last QP; ``qp_diagnostics`` (5) = :data:`DIAGNOSTICS`; ``qp_task_residuals`` (6)
    how far the last solution misses each task,
    :data:`~loco_drake.wbc.controller.TASK_RESIDUALS` (``NO_RESIDUAL`` = -1 after a failed
    QP and before the first tick).

    The kernel (model Context, QP, timing lists) lives on the system: it supports one
    Context at a time.  ``solves``/``failures`` are also kept in the discrete state.

    Pipelined (``pipelined=True``): the QP runs in a second process
    (:class:`~loco_drake.wbc.pipeline.RemoteWholeBodyControl`) while the simulation steps
    the plant, so the two use two CPU cores.  The update at tick ``k`` hands the inputs of
    tick ``k`` to the worker and stores the torques it computed from the inputs of tick
    ``k - 1``: one period more latency than the synchronous controller (whose torques
    computed at tick ``k`` act from the plant step of tick ``k + 1``).

    Args:
        robot: Robot description (same model as the simulated plant).
        config: QP weights, gains and solver.
        period: [s] update period (1e-3: 1 kHz).
        pipelined: Compute the QP in a worker process, one period behind (see above).
    """

    def __init__(self, robot: RobotConfig, config: WbcConfig | None = None,
                 period: float = 1e-3, pipelined: bool = False) -> None:
        super().__init__()
        self.period = check_positive("period", period)
        self.pipelined = bool(pipelined)
        self._has = None
        if self.pipelined:
            from loco_drake.wbc.pipeline import RemoteWholeBodyControl

            self._remote = RemoteWholeBodyControl(robot, config)
            self.kernel = self._remote.local
        else:
            self._remote = None
            self.kernel = WholeBodyControl(robot, config)
        m = self.kernel.model
        self.num_actuators = m.num_actuators
        n_state = m.num_positions + m.num_velocities
        self._state_port = self.DeclareVectorInputPort("plant_state", n_state)
        self._force_port = self.DeclareVectorInputPort("com_force_desired", 3)
        self._momentum_port = self.DeclareVectorInputPort("angular_momentum_reference", 3)
        self._contact_port = self.DeclareVectorInputPort("contact_state", 2)
        self._feet_port = self.DeclareVectorInputPort("foot_references",
                                                      2 * FOOT_REFERENCE_SIZE)
        self._torso_port = self.DeclareVectorInputPort("torso_reference", TORSO_REFERENCE_SIZE)
        self._tau = self.DeclareDiscreteState(m.num_actuators)
        self._diag = self.DeclareDiscreteState(BasicVector(np.array([0.0, 0.0, 0.0, 0.0, 0.0])))
        self._wrench = self.DeclareDiscreteState(12)
        self._residuals = self.DeclareDiscreteState(np.full(len(TASK_RESIDUALS), NO_RESIDUAL))
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclareStateOutputPort("actuation", self._tau)
        self.DeclareStateOutputPort("foot_wrenches", self._wrench)
        self.DeclareStateOutputPort("qp_diagnostics", self._diag)
        self.DeclareStateOutputPort("qp_task_residuals", self._residuals)
        ticket = {self.discrete_state_ticket(self._diag)}
        self.DeclareVectorOutputPort("qp_status", 1, self._calc_status,
                                     prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort("solve_time", 1, self._calc_solve_time,
                                     prerequisites_of_calc=ticket)

    def _initialize(self, context, discrete_state) -> None:
        if self._remote is not None and self._remote.pending:
            self._remote.collect()  # a tick left from a previous simulation
        self._has = None  # check the optional inputs again for this run
        self._update(context, discrete_state, initial=True)

    def _optional_inputs(self, context) -> tuple:
        """Which optional inputs have a value (connected or fixed), checked once per run."""
        if self._has is None:
            self._has = tuple(port.HasValue(context) for port in (
                self._contact_port, self._feet_port, self._torso_port, self._momentum_port))
        return self._has

    def _port_values(self, context) -> tuple:
        """This tick's port values ``(x, contact, force, feet (38,), torso, momentum)``, the
        optional ones None (contact: both feet) when they have no value."""
        has_contact, has_feet, has_torso, has_momentum = self._optional_inputs(context)
        return (self._state_port.Eval(context),
                self._contact_port.Eval(context) if has_contact else _BOTH_IN_CONTACT,
                self._force_port.Eval(context),
                self._feet_port.Eval(context) if has_feet else None,
                self._torso_port.Eval(context) if has_torso else None,
                self._momentum_port.Eval(context) if has_momentum else None)

    def _inputs(self, context) -> ControllerInputs:
        """This tick's kernel inputs from the ports (views of the port values, no copies)."""
        x, contact, force, feet, torso, momentum = self._port_values(context)
        nq = self.kernel.model.num_positions
        return ControllerInputs(
            x[:nq], x[nq:], np.asarray(contact) > 0.5, force,
            None if feet is None else np.reshape(feet, (2, FOOT_REFERENCE_SIZE)),
            torso, momentum)

    def _update(self, context, discrete_state, initial: bool = False) -> None:
        remote = self._remote
        if remote is not None and not initial:
            # Pipelined: store the worker's answer to the last tick, hand it this tick's
            # port values (written straight into the shared array).
            values = self._port_values(context)
            torques, wrenches, success, solve_time, tick_time, residuals = (
                remote.collect_views())
            self._store(discrete_state, torques, wrenches, success, solve_time, tick_time,
                        residuals)
            remote.submit_ports(*values)
            return
        inputs = self._inputs(context)
        if remote is None:
            sol = self.kernel.compute(inputs)
        else:
            sol = remote.compute(inputs)
            remote.submit(inputs)
        self._store(discrete_state, sol.torques, sol.foot_wrenches.ravel(), sol.success,
                    sol.solve_time_s, sol.tick_time_s, sol.task_residuals)

    def _store(self, discrete_state, torques, wrenches, success, solve_time, tick_time,
               residuals) -> None:
        # ``discrete_state`` starts as a copy of the current state: the counters are
        # advanced in place
        discrete_state.set_value(self._tau, torques)
        discrete_state.set_value(self._wrench, wrenches)
        discrete_state.set_value(self._residuals, residuals)
        diag = discrete_state.get_mutable_value(self._diag)
        diag[0] = 1.0 if success else 0.0
        diag[1] = solve_time
        diag[2] = tick_time
        diag[3] += 1.0
        if not success:
            diag[4] += 1.0

    def _calc_status(self, context, output) -> None:
        output.SetAtIndex(0, context.get_discrete_state(self._diag).get_value()[0])

    def _calc_solve_time(self, context, output) -> None:
        output.SetAtIndex(0, context.get_discrete_state(self._diag).get_value()[1])

    def counts(self, root_context) -> tuple[int, int]:
        """``(solves, failures)`` accumulated in the diagram's ``root_context``."""
        diag = self.GetMyContextFromRoot(root_context).get_discrete_state(self._diag)
        return int(diag.GetAtIndex(3)), int(diag.GetAtIndex(4))


def AddWholeBodyController(builder: DiagramBuilder, plant, robot_instance, robot: RobotConfig,
                           config: WbcConfig | None = None, period: float = 1e-3,
                           pipelined: bool = False, state_port=None) -> WholeBodyController:
    """Add a :class:`WholeBodyController` wired to ``plant``'s state (or the measured
    ``state_port``, e.g. delayed and noisy) and actuation ports of ``robot_instance``; the
    reference inputs are left to the caller."""
    controller = builder.AddSystem(WholeBodyController(robot, config, period, pipelined))
    controller.set_name("whole_body_controller")
    state_port = plant.get_state_output_port(robot_instance) if state_port is None \
        else state_port
    builder.Connect(state_port, controller.GetInputPort("plant_state"))
    builder.Connect(controller.GetOutputPort("actuation"),
                    plant.get_actuation_input_port(robot_instance))
    return controller
