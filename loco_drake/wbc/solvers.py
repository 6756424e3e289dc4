"""QP solvers for a ``MathematicalProgram`` of the form

    min ½ xᵀ H x + fᵀ x   s.t.   lb ≤ x ≤ ub,   l ≤ A x ≤ u

* :class:`DaqpProgramSolver` reads the program's current matrices from its bindings
  (quadratic and linear costs, linear (equality) constraints, bounding boxes), eliminates
  the variables fixed by their box (``lb = ub``, e.g. the forces of a foot out of contact),
  Jacobi-scales the rest (``x = S x̃`` with ``S = diag(H)^-1/2``, constraint rows
  normalised) and solves with DAQP's dense active-set method, warm-started from the
  previous active set.
* :class:`DrakeProgramSolver` calls Drake's ``OsqpSolver`` or ``ClarabelSolver`` on the
  program (the cross-check and a selectable alternative).

Both return a :class:`QpResult`; only a fully optimal exit counts as success (OSQP's
"solved inaccurate", Clarabel's "almost solved", DAQP's non-1 exit flags are failures).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import daqp
import numpy as np
from pydrake.solvers import ClarabelSolver, MathematicalProgram, OsqpSolver, SolverOptions

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import check_choice
from loco_drake.wbc.kernels import daqp_solution, jacobi_scale_qp

SOLVERS = ("daqp", "osqp", "clarabel")

#: Tighter-than-default OSQP tolerances (its defaults, 1e-3, are far too loose here);
#: no polishing (it prints to stdout whenever no constraint is active).
_OSQP_DEFAULTS = {"eps_abs": 1e-7, "eps_rel": 1e-7, "max_iter": 20000, "polishing": 0}
#: Clarabel's defaults (1e-8) often end "AlmostSolved" on this QP; 1e-7 converges.
_CLARABEL_DEFAULTS = {"tol_gap_abs": 1e-7, "tol_gap_rel": 1e-7, "tol_feas": 1e-7}


@dataclass
class QpResult:
    """Outcome of one QP solve.

    Attributes:
        x: Solution (n,) (undefined when ``success`` is False).
        success: True only for a fully optimal exit.
        status: Solver-specific status (DAQP exit flag, OSQP status value, Clarabel name).
        solve_time_s: [s] wall time of reading the program and solving.
        iterations: Solver iterations (-1 if unknown).
    """

    x: np.ndarray
    success: bool
    status: object
    solve_time_s: float
    iterations: int = -1


class _ProgramMatrices:
    """Reads a program's current QP data into dense arrays (index maps made once).

    The common case (one quadratic cost, one linear constraint and one bounding box, each
    over all variables in order) reads the bindings' arrays directly without scattering.
    """

    def __init__(self, prog: MathematicalProgram) -> None:
        if prog.linear_complementarity_constraints() or prog.generic_constraints() or \
                prog.generic_costs() or prog.lorentz_cone_constraints():
            raise ConfigError("program has constraints or costs that are not a QP's")
        self.n = n = prog.num_vars()
        index = prog.FindDecisionVariableIndices
        full = np.arange(n)

        def indexed(bindings):
            return [(b.evaluator(), np.asarray(index(b.variables()))) for b in bindings]

        self.quadratic = indexed(prog.quadratic_costs())
        self.linear_costs = indexed(prog.linear_costs())
        self.rows = indexed(list(prog.linear_constraints())
                            + list(prog.linear_equality_constraints()))
        self.boxes = indexed(prog.bounding_box_constraints())
        self.num_rows = sum(e.num_constraints() for e, _ in self.rows)
        self.fast = (len(self.quadratic) == 1 and not self.linear_costs and len(self.rows) <= 1
                     and len(self.boxes) == 1
                     and all(idx.size == n and np.array_equal(idx, full)
                             for _, idx in self.quadratic + self.rows + self.boxes))
        self.A = np.zeros((self.num_rows, n))
        self.lower = np.zeros(self.num_rows)
        self.upper = np.zeros(self.num_rows)

    def set(self, H, f, lb, ub, A=None, lower=None, upper=None) -> None:
        """Set ``H, f, A, lower, upper, lb, ub`` to the given arrays (no copies): the
        coefficients just written into the bindings, for a program of the fast form."""
        if not self.fast:
            raise ConfigError("coefficients can be handed over only for a program with one "
                              "quadratic cost, at most one linear constraint and one "
                              "bounding box, each over all variables in order")
        self.H, self.f, self.lb, self.ub = H, f, lb, ub
        if self.rows:
            self.A, self.lower, self.upper = A, lower, upper

    def read(self) -> None:
        """Set ``H, f, A, lower, upper, lb, ub`` from the bindings' current coefficients."""
        if self.fast:
            cost = self.quadratic[0][0]
            self.H, self.f = cost.Q(), cost.b()
            if self.rows:
                e = self.rows[0][0]
                self.A, self.lower, self.upper = e.GetDenseA(), e.lower_bound(), e.upper_bound()
            box = self.boxes[0][0]
            self.lb, self.ub = box.lower_bound(), box.upper_bound()
            return
        n = self.n
        self.H = np.zeros((n, n))
        self.f = np.zeros(n)
        for e, idx in self.quadratic:
            self.H[np.ix_(idx, idx)] += e.Q()
            self.f[idx] += e.b()
        for e, idx in self.linear_costs:
            self.f[idx] += e.a()
        row = 0
        self.A = np.zeros((self.num_rows, n))
        for e, idx in self.rows:
            m = e.num_constraints()
            self.A[row:row + m, idx] = e.GetDenseA()
            self.lower[row:row + m] = e.lower_bound()
            self.upper[row:row + m] = e.upper_bound()
            row += m
        self.lb = np.full(n, -np.inf)
        self.ub = np.full(n, np.inf)
        for e, idx in self.boxes:
            self.lb[idx] = np.maximum(self.lb[idx], e.lower_bound())
            self.ub[idx] = np.minimum(self.ub[idx], e.upper_bound())


class DaqpProgramSolver:
    """Solve a QP ``MathematicalProgram`` with DAQP (dense active set), Jacobi-scaled.

    Scaling: ``x = S x̃`` with ``S = diag(H)^-1/2`` gives ``H̃ = S H S`` (unit diagonal),
    ``f̃ = S f``, bounds ``lb/s ≤ x̃ ≤ ub/s`` and rows ``A S`` normalised to unit length.
    DAQP reads the upper triangle of ``H̃``.

    Warm start: each solve passes DAQP the previous optimal active set (constraint
    ``sense`` flags from the signs of the previous multipliers), so a tick whose active
    set did not change takes one iteration.  (DAQP's one-shot ``solve`` with these flags
    measured faster here than updating a persistent ``daqp.Model``.)

    The program's bindings are fixed at construction (their coefficients may change
    between solves).

    Args:
        prog: The program (quadratic cost, linear constraints, bounding boxes only).
        settings: DAQP settings, e.g. ``{"iter_limit": 1000, "primal_tol": 1e-6}``.
        warm_start: Start from the previous active set.
    """

    def __init__(self, prog: MathematicalProgram, settings: dict | None = None,
                 warm_start: bool = True) -> None:
        self._data = _ProgramMatrices(prog)
        self._settings = dict(settings or {})
        self._warm = bool(warm_start)
        self._sense = None
        self._buffers = {}  # reduced scaled data per set of fixed variables

    def Solve(self, coefficients: tuple | None = None) -> QpResult:
        """Read the program's current data and solve; see :class:`QpResult`.

        Args:
            coefficients: ``(H, f, lb, ub, A, lower, upper)`` exactly as just written into
                the program's bindings (:meth:`WholeBodyQp.update
                <loco_drake.wbc.qp.WholeBodyQp.update>` does both): solved without reading
                them back from the bindings (a copy of each, and of the sparse rows into
                a dense matrix).  None: read the bindings.
        """
        start = time.perf_counter()
        data = self._data
        if coefficients is None:
            data.read()
        else:
            data.set(*coefficients)
        n, m = data.n, data.num_rows
        lb, ub = np.ascontiguousarray(data.lb), np.ascontiguousarray(data.ub)
        fixed = lb == ub
        key = fixed.tobytes()
        buffers = self._buffers.get(key)
        if buffers is None:
            free = np.flatnonzero(~fixed)
            k = free.size
            buffers = (free, np.empty((k, k)), np.empty(k), np.empty((m, k)), np.empty(k + m),
                       np.empty(k + m), np.empty(k), np.concatenate((free, n + np.arange(m))),
                       np.empty(n))
            self._buffers[key] = buffers
        free, Hs, fs, As, bu, bl, s, sense_index, x = buffers
        A = np.ascontiguousarray(data.A, dtype=float).reshape(m, n)
        jacobi_scale_qp(np.ascontiguousarray(data.H), np.ascontiguousarray(data.f), A,
                        np.ascontiguousarray(data.lower), np.ascontiguousarray(data.upper),
                        lb, ub, free, Hs, fs, As, bu, bl, s)
        sense = self._sense
        if self._warm and sense is not None:
            # the previous active set of the full problem, on this tick's free variables
            xs, _, exitflag, info = daqp.solve(Hs, fs, As, bu, bl, sense[sense_index],
                                               **self._settings)
        else:
            xs, _, exitflag, info = daqp.solve(Hs, fs, As, bu, bl, **self._settings)
        if sense is None:
            sense = np.zeros(n + m, dtype=np.int32)
        finite = daqp_solution(xs, info["lam"], s, lb, free, sense_index, x, sense)
        success = exitflag == 1 and finite
        # Active set of the full problem for the next tick (a fixed variable counts as
        # inactive); from scratch after a failure.
        self._sense = sense if success and self._warm else None
        return QpResult(x.copy(), success, int(exitflag), time.perf_counter() - start,
                        int(info["iterations"]))


class DrakeProgramSolver:
    """Solve the program with Drake's OSQP or Clarabel (never the generic ``Solve``).

    Args:
        prog: The program.
        name: ``"osqp"`` or ``"clarabel"``.
        options: Solver options (name -> value) for that solver.
    """

    def __init__(self, prog: MathematicalProgram, name: str = "osqp",
                 options: dict | None = None) -> None:
        check_choice("solver", name, ("osqp", "clarabel"))
        self._prog = prog
        self._name = name
        self._solver = OsqpSolver() if name == "osqp" else ClarabelSolver()
        if not self._solver.available():
            raise ConfigError(f"solver={name!r} is not available in this Drake build")
        self._options = SolverOptions()
        defaults = _OSQP_DEFAULTS if name == "osqp" else _CLARABEL_DEFAULTS
        for key, value in {**defaults, **(options or {})}.items():
            self._options.SetOption(self._solver.solver_id(), key, value)
        self._guess = None

    def Solve(self) -> QpResult:
        """Solve the program's current data; see :class:`QpResult`."""
        start = time.perf_counter()
        result = self._solver.Solve(self._prog, self._guess, self._options)
        details = result.get_solver_details()
        if self._name == "osqp":
            status = int(details.status_val)
            success = result.is_success() and status == 1  # OSQP_SOLVED only
            iterations = int(details.iter)
        else:
            status = str(details.status)
            success = result.is_success() and status == "Solved"
            iterations = int(getattr(details, "iterations", -1))
        x = result.GetSolution()
        if success:
            self._guess = x
        return QpResult(x, success, status, time.perf_counter() - start, iterations)


def make_solver(prog: MathematicalProgram, name: str, options: dict | None = None):
    """The solver ``name`` (one of :data:`SOLVERS`) for ``prog``."""
    check_choice("solver", name, SOLVERS)
    if name == "daqp":
        return DaqpProgramSolver(prog, options)
    return DrakeProgramSolver(prog, name, options)
