"""The whole-body QP (4.31) as one ``MathematicalProgram``, built once and updated per tick.

    min_u  ½ uᵀ H u + fᵀ u                      H = Σ D_iᵀ W_i D_i,  f = -Σ D_iᵀ W_i d_i (4.30)
    s.t.   -τ_max ≤ τ ≤ τ_max,   0 ≤ p ≤ p_max  (p_max = 0 for feet out of contact)   (4.31)
           q̈_lo - S v̇_0 ≤ S Q u ≤ q̈_hi - S v̇_0   (ACA rows on the joint accelerations)

The program holds three bindings: one quadratic cost (the summed task blocks), one linear
constraint (the ACA rows) and one bounding box; each tick only their coefficients change
(``UpdateCoefficients`` / ``set_bounds``), never the structure.  A solver from
``loco_drake.wbc.solvers`` is made once and solves the program's current data: Drake's
solvers read the program, DAQP is handed the arrays that :meth:`WholeBodyQp.update` has
just written into it (the same values, without reading them back out of the bindings).
"""

from __future__ import annotations

import numpy as np
from pydrake.solvers import MathematicalProgram

from loco_drake.wbc.layout import DecisionLayout
from loco_drake.wbc.solvers import DaqpProgramSolver, QpResult, make_solver


class WholeBodyQp:
    """The QP (4.31) over ``u = [τ_act; p]`` with a selectable solver.

    Args:
        layout: Decision-variable layout.
        num_limit_rows: Number of linear inequality rows (ACA rows; 0 for none).
        solver: ``"daqp"``, ``"osqp"`` or ``"clarabel"``.
        solver_options: Options for that solver.

    Attributes:
        prog: The ``MathematicalProgram``.
        u: Its decision variables, in :class:`DecisionLayout` order.
        cost, limits, box: The bindings updated by :meth:`update`.
    """

    def __init__(self, layout: DecisionLayout, num_limit_rows: int, solver: str = "daqp",
                 solver_options: dict | None = None) -> None:
        n = layout.size
        self.layout = layout
        self.prog = MathematicalProgram()
        self.u = self.prog.NewContinuousVariables(n, "u")
        self.cost = self.prog.AddQuadraticCost(np.eye(n), np.zeros(n), self.u, is_convex=True)
        self.limits = None
        if num_limit_rows > 0:
            inf = np.full(num_limit_rows, np.inf)
            self.limits = self.prog.AddLinearConstraint(
                np.zeros((num_limit_rows, n)), -inf, inf, self.u)
        self.box = self.prog.AddBoundingBoxConstraint(-np.ones(n), np.ones(n), self.u)
        self.solver_name = solver
        self.solver = make_solver(self.prog, solver, solver_options)
        # DAQP takes the coefficients of the last update directly (see the module docstring)
        self._hand_over = isinstance(self.solver, DaqpProgramSolver)
        self._coefficients = None

    def update(self, H, f, lb, ub, A=None, lower=None, upper=None) -> None:
        """Replace the coefficients: cost ``(H, f)``, box ``[lb, ub]``, rows ``lower ≤ A u ≤ upper``."""
        self.cost.evaluator().UpdateCoefficients(H, f, 0.0, True)
        self.box.evaluator().set_bounds(lb, ub)
        if self.limits is not None:
            self.limits.evaluator().UpdateCoefficients(A, lower, upper)
        if self._hand_over:
            self._coefficients = (H, f, lb, ub, A, lower, upper)

    def solve(self) -> QpResult:
        """Solve with the configured solver (success only for an optimal exit): the
        program's current data, which the last :meth:`update` wrote.  The arrays given to
        that update must not have changed since."""
        if self._coefficients is not None:
            return self.solver.Solve(self._coefficients)
        return self.solver.Solve()
