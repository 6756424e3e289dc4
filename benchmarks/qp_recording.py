"""Recording of the controller's inputs and QPs from short closed-loop runs (shared by the
QP, PlaCo and scaling benchmarks; not a benchmark itself).

:func:`record` simulates a standing push or the start of a flat walk and, after every
controller tick in the chosen window, stores a copy of the tick's
:class:`~loco_drake.wbc.inputs.ControllerInputs` (``q, v, contact, F_des``, foot, torso and
angular momentum references) and a copy of the program's current matrices, read back from the
``MathematicalProgram`` bindings (cost ``Q, b``, box, ACA rows).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.analysis import Simulator

from loco_drake.experiments import get_experiment
from loco_drake.experiments.config import PushConfig
from loco_drake.wbc.inputs import ControllerInputs


@dataclass
class QpSnapshot:
    """``min ½ uᵀHu + fᵀu  s.t.  lb ≤ u ≤ ub,  lower ≤ A u ≤ upper`` of one tick."""

    H: np.ndarray
    f: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    A: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    def objective(self, x: np.ndarray) -> float:
        """``½ xᵀHx + fᵀx``."""
        return float(0.5 * x @ self.H @ x + self.f @ x)

    def violation(self, x: np.ndarray) -> float:
        """Largest bound or row violation of ``x`` (0 if feasible) [units of u / of A u]."""
        ax = self.A @ x
        return float(max(0.0, np.max(self.lb - x), np.max(x - self.ub),
                         np.max(self.lower - ax, initial=0.0),
                         np.max(ax - self.upper, initial=0.0)))


@dataclass
class Recording:
    """Ticks of one run: the controller inputs and the QP of each recorded tick."""

    name: str
    robot: str
    inputs: list = field(default_factory=list)  # ControllerInputs (copies)
    qps: list = field(default_factory=list)
    layout: object = None
    num_limit_rows: int = 0


def snapshot(qp) -> QpSnapshot:
    """Copy of the current data of a :class:`~loco_drake.wbc.qp.WholeBodyQp` program."""
    cost = qp.cost.evaluator()
    box = qp.box.evaluator()
    n = qp.layout.size
    if qp.limits is not None:
        e = qp.limits.evaluator()
        A, lower, upper = e.GetDenseA().copy(), e.lower_bound().copy(), e.upper_bound().copy()
    else:
        A, lower, upper = np.zeros((0, n)), np.zeros(0), np.zeros(0)
    return QpSnapshot(cost.Q().copy(), cost.b().copy(), box.lower_bound().copy(),
                      box.upper_bound().copy(), A, lower, upper)


def record(kind: str, start: float, stop: float, stride: int = 1,
           robot: str = "loco_humanoid") -> Recording:
    """Simulate and record every ``stride``-th tick with ``start <= t < stop`` [s].

    Args:
        kind: ``"stand"`` (100 N torso push along x at 0.5 s for 0.1 s) or ``"walk"``
            (the ``flat`` walking scenario: double support, then steps of 0.8 s).
        start, stop: recording window [s] of simulated time.
        stride: keep every ``stride``-th tick of the window.
        robot: bundled robot name.
    """
    if kind == "stand":
        stand = get_experiment("stand")
        push = PushConfig(force=100.0, direction="x", start=0.5, duration=0.1, height=0.25)
        built = stand.build(stand.make_config("push", robot=robot, duration=stop, push=push,
                                              log_period=0.05, pipelined_controller=False))
        period = built.controller.period
    elif kind == "walk":
        walk = get_experiment("walk")
        built = walk.build(walk.make_config("flat", robot=robot, duration=stop,
                                            pipelined_controller=False))
        period = built.controller.period
    else:
        raise ValueError(f"kind={kind!r} must be 'stand' or 'walk'")
    kernel = built.controller.kernel
    rec = Recording(kind, robot, layout=kernel.layout,
                    num_limit_rows=kernel.qp.limits.evaluator().num_constraints()
                    if kernel.qp.limits is not None else 0)
    assemble = kernel.assemble
    count = [0]

    def copy(value):
        return None if value is None else np.array(value)

    def recording_assemble(inputs: ControllerInputs):
        ok = assemble(inputs)
        k = count[0]
        count[0] += 1
        t = k * period
        if start <= t < stop and (k - round(start / period)) % stride == 0:
            rec.inputs.append(ControllerInputs(
                np.array(inputs.q), np.array(inputs.v), tuple(bool(c) for c in inputs.contact),
                np.array(inputs.com_force), copy(inputs.foot_references),
                copy(inputs.torso_reference), copy(inputs.angular_momentum_reference)))
            rec.qps.append(snapshot(kernel.qp))
        return ok

    kernel.assemble = recording_assemble  # the tick calls self.assemble(...)
    simulator = Simulator(built.diagram)
    simulator.Initialize()
    simulator.AdvanceTo(stop)
    return rec
