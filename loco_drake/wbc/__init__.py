"""Whole-body control (chapter 4): contact model, tasks and the QP on ``MathematicalProgram``.

Modules: :mod:`~loco_drake.wbc.layout` (decision variables, friction pyramid),
:mod:`~loco_drake.wbc.model` (controller-side dynamics terms), :mod:`~loco_drake.wbc.tasks`
and :mod:`~loco_drake.wbc.orientation` (task kernels), :mod:`~loco_drake.wbc.qp` and
:mod:`~loco_drake.wbc.solvers` (the program and its DAQP/OSQP/Clarabel solvers),
:mod:`~loco_drake.wbc.references` (reference inputs), :mod:`~loco_drake.wbc.inputs` (one
tick's inputs), :mod:`~loco_drake.wbc.config` and :mod:`~loco_drake.wbc.controller` (the
controller kernel).
"""

from loco_drake.wbc.config import WbcConfig
from loco_drake.wbc.controller import WbcSolution, WholeBodyControl
from loco_drake.wbc.inputs import ControllerInputs
from loco_drake.wbc.layout import DecisionLayout, foot_force_basis, pyramid_edges
from loco_drake.wbc.model import ControllerModel
from loco_drake.wbc.qp import WholeBodyQp
from loco_drake.wbc.references import FOOT_REFERENCE_SIZE, TORSO_REFERENCE_SIZE, foot_reference
from loco_drake.wbc.solvers import DaqpProgramSolver, DrakeProgramSolver, QpResult

__all__ = [
    "FOOT_REFERENCE_SIZE", "TORSO_REFERENCE_SIZE", "ControllerInputs", "ControllerModel",
    "DaqpProgramSolver", "DecisionLayout", "DrakeProgramSolver", "QpResult", "WbcConfig",
    "WbcSolution", "WholeBodyControl", "WholeBodyQp", "foot_force_basis", "foot_reference",
    "pyramid_edges",
]
