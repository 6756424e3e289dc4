"""Compiled per-tick arithmetic of the whole-body QP (numba, ``nopython`` mode).

The controller tick is dominated by many small dense operations on matrices of a few dozen
rows; called one by one from Python each costs more in call overhead than in arithmetic.
These kernels do the same arithmetic in one compiled call, writing into preallocated
arrays (no allocation per tick):

* :func:`assemble_task_qp`: the contact-force columns ``J_cᵀ E``, the Cholesky solve of
  (4.7), the CoM-wrench torque rows (4.11)-(4.13), the foot/torso task rows (4.21), (4.24),
  the posture rows (4.26)-(4.27), the cost (4.30) ``H = Dᵀ W D + Λ``, ``f = -Dᵀ W d``, and
  the ACA rows (3.9)-(3.13);
* :func:`jacobi_scale_qp`: the fixed-variable elimination and Jacobi scaling of a QP for
  the DAQP adapter;
* :func:`daqp_solution`: the full solution and the next warm-start active set from a
  reduced, scaled DAQP solution;
* :func:`foot_wrenches_from_forces`: each foot's contact wrench from the magnitudes ``p``;
* :func:`task_residual_norms`: how far a solution misses each task group, ``D u - d``.

The loops are plain and written for row-major arrays; ``tests/test_wbc_kernels.py``
checks every output against the numpy expressions of the same formulas.  Compiled code is
cached next to this file (first use in a fresh install compiles for a few seconds).
"""

from __future__ import annotations

import math

from numba import njit

#: Compile options: cached; reassociation allowed so that LLVM vectorises the dot products,
#: but no "finite math" assumption (non-finite inputs must stay detectable).
_JIT = {"cache": True, "nogil": True,
        "fastmath": {"reassoc", "contract", "arcp", "nsz"}}


@njit(**_JIT)
def cholesky_solve(M, rhs, L, X):
    """``X = M⁻¹ rhs`` for a symmetric positive definite ``M`` (n, n); ``L`` (n, n) receives
    the Cholesky factor ``M = L Lᵀ``.  Returns False if ``M`` is not positive definite."""
    n = M.shape[0]
    nc = rhs.shape[1]
    for j in range(n):
        s = M[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:
            return False
        L[j, j] = math.sqrt(s)
        inv = 1.0 / L[j, j]
        for i in range(j + 1, n):
            s = M[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s * inv
    for i in range(n):  # L Y = rhs
        for c in range(nc):
            X[i, c] = rhs[i, c]
        for k in range(i):
            lik = L[i, k]
            for c in range(nc):
                X[i, c] -= lik * X[k, c]
        inv = 1.0 / L[i, i]
        for c in range(nc):
            X[i, c] *= inv
    for i in range(n - 1, -1, -1):  # Lᵀ X = Y
        for k in range(i + 1, n):
            lki = L[k, i]
            for c in range(nc):
                X[i, c] -= lki * X[k, c]
        inv = 1.0 / L[i, i]
        for c in range(nc):
            X[i, c] *= inv
    return True


@njit(**_JIT)
def contact_force_columns(corner_jacobian, edges, out, col0):
    """``out[:, col0:] = J_cᵀ E`` for one foot: corner ``c``'s translational Jacobian rows
    ``3c:3c+3`` times the unit edge forces ``edges`` (3, n_e) give the generalized force of
    each magnitude ``p_{c,e}`` (4.5)."""
    nv = corner_jacobian.shape[1]
    ne = edges.shape[1]
    nc = corner_jacobian.shape[0] // 3
    for c in range(nc):
        for e in range(ne):
            ex, ey, ez = edges[0, e], edges[1, e], edges[2, e]
            col = col0 + c * ne + e
            for i in range(nv):
                out[i, col] = (corner_jacobian[3 * c, i] * ex + corner_jacobian[3 * c + 1, i] * ey
                               + corner_jacobian[3 * c + 2, i] * ez)


@njit(**_JIT)
def com_torque_rows(corner_positions, com, edges, D, col0):
    """``D[0:3, col0:]``: torque about the CoM of each unit edge force, ``(p_c - x) × u_e``
    (the angular rows of the CoM wrench map (4.11)); corners (n_c, 3) in force order."""
    ne = edges.shape[1]
    for c in range(corner_positions.shape[0]):
        rx = corner_positions[c, 0] - com[0]
        ry = corner_positions[c, 1] - com[1]
        rz = corner_positions[c, 2] - com[2]
        for e in range(ne):
            ux, uy, uz = edges[0, e], edges[1, e], edges[2, e]
            col = col0 + c * ne + e
            D[0, col] = ry * uz - rz * uy
            D[1, col] = rz * ux - rx * uz
            D[2, col] = rx * uy - ry * ux


@njit(**_JIT)
def weighted_normal_equations(D, d, w, damping, H, f, DT, WDT):
    """Cost (4.30) of the weighted task rows ``D u ≈ d``: ``H = Dᵀ diag(w) D + diag(Λ)``,
    ``f = -Dᵀ diag(w) d``.  ``DT, WDT`` (n_u, n_rows) are scratch for ``Dᵀ`` and
    ``(W D)ᵀ`` (contiguous rows make each entry of ``H`` one vectorised dot product)."""
    nr, nu = D.shape
    for r in range(nr):
        wr = w[r]
        for i in range(nu):
            DT[i, r] = D[r, i]
            WDT[i, r] = wr * D[r, i]
    for i in range(nu):
        a = DT[i]
        for j in range(i, nu):
            b = WDT[j]
            s = 0.0
            for r in range(nr):
                s += a[r] * b[r]
            H[i, j] = s
            H[j, i] = s
        H[i, i] += damping[i]
        b = WDT[i]
        s = 0.0
        for r in range(nr):
            s += b[r] * d[r]
        f[i] = -s


@njit(**_JIT)
def assemble_task_qp(M, rhs, corner_jacobians, edges, bias, task_jacobian, task_bias,
                     task_acceleration, corner_positions, com, q_act, v_act, v_index,
                     posture_reference, posture_kp, posture_kd, w, damping,
                     aca_limits, aca_gains, L, X, DT, WDT, D, d, H, f, limit_rows,
                     limit_lower, limit_upper):
    """One tick of the QP assembly (see the module docstring); returns False if ``M`` is not
    positive definite (the outputs are then undefined).

    Args:
        M: (n_v, n_v) mass matrix.
        rhs: (n_v, n_u + 1) right-hand side of (4.7); columns ``0:n_a`` hold ``B`` on entry,
            the force columns and the last column (``-n``) are written here.
        corner_jacobians: (2, 3 n_c, n_v) translational Jacobians of each foot's corners.
        edges: (3, n_e) unit pyramid edge forces.
        bias: (n_v,) ``n = C v - τ_g``.
        task_jacobian, task_bias: (15, n_v), (15,) rows ``J`` and ``J̇ v`` of the left sole,
            right sole ([ω; v] each) and torso (ω).
        task_acceleration: (15,) desired task accelerations.
        corner_positions: (2 n_c, 3) corner positions (force order) [m]; ``com`` (3,) [m].
        q_act, v_act: (n_a,) joint positions [rad] and rates [rad/s]; ``v_index`` (n_a,)
            their indices in ``v``.
        posture_reference, posture_kp, posture_kd: posture task (4.26)-(4.27).
        w, damping: (n_rows,) row weights, (n_u,) damping weights (4.28).
        aca_limits: (4, n_a) rows ``q_min, q_max, q̇_max`` and a flag row (> 0: add the ACA
            rows); ``aca_gains`` (3,) ``[stiffness, damping, velocity eigenvalue]`` (3.9)-(3.10).
        L, X: scratch (n_v, n_v), (n_v, n_u + 1); ``X = [Q, v̇_0]`` on return.
        DT, WDT: scratch (n_u, n_rows) for :func:`weighted_normal_equations`.
        D, d, H, f, limit_rows, limit_lower, limit_upper: outputs (rows 3:6 of ``D`` and
            ``d[3:6]``, the CoM force rows, are left to the caller).
    """
    na = q_act.shape[0]
    nv, nu = M.shape[0], H.shape[0]
    nf = (nu - na) // 2
    for k in range(2):
        contact_force_columns(corner_jacobians[k], edges, rhs, na + k * nf)
    for i in range(nv):
        rhs[i, nu] = -bias[i]
    if not cholesky_solve(M, rhs, L, X):
        return False
    com_torque_rows(corner_positions, com, edges, D, na)
    # Task rows (4.21), (4.24): J v̇ = a_des - J̇ v with v̇ = Q u + v̇_0.
    nt = task_jacobian.shape[0]
    for r in range(nt):
        row = 6 + r
        for c in range(nu):
            D[row, c] = 0.0
        acc = 0.0
        for i in range(nv):
            jri = task_jacobian[r, i]
            if jri != 0.0:
                for c in range(nu):
                    D[row, c] += jri * X[i, c]
                acc += jri * X[i, nu]
        d[row] = task_acceleration[r] - acc - task_bias[r]
    # Posture rows (4.26)-(4.27) on the actuated joint accelerations S v̇.
    base = 6 + nt
    for j in range(na):
        vi = v_index[j]
        for c in range(nu):
            D[base + j, c] = X[vi, c]
        d[base + j] = (-posture_kp * (q_act[j] - posture_reference[j]) - posture_kd * v_act[j]
                       - X[vi, nu])
    weighted_normal_equations(D, d, w, damping, H, f, DT, WDT)
    if aca_limits.shape[1] and aca_limits[3, 0] > 0.0:
        # ACA rows (3.9)-(3.13), normalised to unit length.
        kq, kv, lam = aca_gains[0], aca_gains[1], aca_gains[2]
        for j in range(na):
            vi = v_index[j]
            q, qd = q_act[j], v_act[j]
            lower = max(-kq * (q - aca_limits[0, j]) + kv * qd, lam * (qd + aca_limits[2, j]))
            upper = min(-kq * (q - aca_limits[1, j]) + kv * qd, lam * (qd - aca_limits[2, j]))
            upper = max(upper, lower)
            norm = 0.0
            for c in range(nu):
                norm += X[vi, c] * X[vi, c]
            scale = 1.0 / math.sqrt(norm) if norm > 0.0 else 1.0
            for c in range(nu):
                limit_rows[j, c] = X[vi, c] * scale
            limit_lower[j] = (lower - X[vi, nu]) * scale
            limit_upper[j] = (upper - X[vi, nu]) * scale
    return True


@njit(**_JIT)
def jacobi_scale_qp(H, f, A, lower, upper, lb, ub, free, Hs, fs, As, bu, bl, s):
    """Reduced, Jacobi-scaled QP for the DAQP adapter.

    Variables with ``lb = ub`` are fixed at that value and eliminated: only the ``free``
    indices (k,) remain, with ``f_F + H_FX x_X`` as linear term and the rows' bounds moved
    by ``A_X x_X``.  Then ``x_F = S x̃`` with ``S = diag(H_FF)^-1/2`` (non-positive
    diagonal entries: 1): ``H̃ = S H_FF S``, ``f̃ = S f``, box ``lb/s ≤ x̃ ≤ ub/s`` and rows
    ``A_F S`` normalised to unit length.  DAQP's bounds ``bu, bl`` stack the box (first
    ``k``) and the rows.  Outputs are sized for ``k`` free variables.
    """
    n = H.shape[0]
    k = free.shape[0]
    for a in range(k):
        h = H[free[a], free[a]]
        s[a] = 1.0 / math.sqrt(h) if h > 0.0 else 1.0
    for a in range(k):
        i = free[a]
        sa = s[a]
        acc = f[i]
        for j in range(n):
            if lb[j] == ub[j]:
                acc += H[i, j] * lb[j]
        fs[a] = acc * sa
        bu[a] = ub[i] / sa
        bl[a] = lb[i] / sa
        for b in range(k):
            Hs[a, b] = H[i, free[b]] * sa * s[b]
    for r in range(A.shape[0]):
        shift = 0.0
        for j in range(n):
            if lb[j] == ub[j]:
                shift += A[r, j] * lb[j]
        norm = 0.0
        for a in range(k):
            v = A[r, free[a]] * s[a]
            As[r, a] = v
            norm += v * v
        inv = 1.0 / math.sqrt(norm) if norm > 0.0 else 1.0
        for a in range(k):
            As[r, a] *= inv
        bu[k + r] = (upper[r] - shift) * inv
        bl[k + r] = (lower[r] - shift) * inv


@njit(cache=True, nogil=True)
def daqp_solution(xs, lam, s, lb, free, sense_index, x, sense):
    """Undo :func:`jacobi_scale_qp`: ``x[free] = s xs``, the fixed variables at ``lb``;
    set the DAQP constraint-sense flags ``sense`` (n + m,) of the full problem from the
    reduced multipliers ``lam`` (active: 1, at its upper bound: 1 + 2; fixed variables
    inactive).  Returns whether ``x`` is finite (no ``fastmath``: NaN stays detectable)."""
    for i in range(x.shape[0]):
        x[i] = lb[i]
    for i in range(sense.shape[0]):
        sense[i] = 0
    finite = True
    for a in range(free.shape[0]):
        value = xs[a] * s[a]
        x[free[a]] = value
        if not math.isfinite(value):
            finite = False
    for c in range(lam.shape[0]):
        flag = 0
        if lam[c] != 0.0:
            flag = 1
            if lam[c] < 0.0:
                flag = 3
        sense[sense_index[c]] = flag
    return finite


@njit(**_JIT)
def foot_wrenches_from_forces(D, forces, com, sole_positions, na, out):
    """(2, 6) wrench ``[τ; F]`` of each foot about its sole origin (world) from the
    magnitudes ``p``: the CoM wrench rows ``D[0:6, n_a:]`` per foot, the torque shifted
    by ``τ_S = τ_com + (x_com - p_S) × F``."""
    nf = forces.shape[0] // 2
    for k in range(2):
        for r in range(6):
            acc = 0.0
            for i in range(nf):
                acc += D[r, na + k * nf + i] * forces[k * nf + i]
            out[k, r] = acc
        rx = com[0] - sole_positions[k, 0]
        ry = com[1] - sole_positions[k, 1]
        rz = com[2] - sole_positions[k, 2]
        fx, fy, fz = out[k, 3], out[k, 4], out[k, 5]
        out[k, 0] += ry * fz - rz * fy
        out[k, 1] += rz * fx - rx * fz
        out[k, 2] += rx * fy - ry * fx


@njit(**_JIT)
def task_residual_norms(D, d, u, r, out):
    """Unweighted task errors of a solution ``u`` from the rows ``r = D u - d`` (written into
    ``r``, the residuals of the cost (4.30) without its weights), into ``out`` (6,): the
    Euclidean norms of the CoM torque rows 0-2 [N m] and force rows 3-5 [N] (4.11)-(4.13),
    of each foot's linear acceleration rows 9-11 and 15-17 [m/s²] (4.21), of the torso
    rows 18-20 [rad/s²] (4.24), and the root mean square of the posture rows 21- [rad/s²]
    (4.27)."""
    rows, cols = D.shape
    for i in range(rows):
        acc = -d[i]
        for j in range(cols):
            acc += D[i, j] * u[j]
        r[i] = acc
    for g, start in enumerate((0, 3, 9, 15, 18)):
        acc = 0.0
        for i in range(start, start + 3):
            acc += r[i] * r[i]
        out[g] = math.sqrt(acc)
    acc = 0.0
    for i in range(21, rows):
        acc += r[i] * r[i]
    out[5] = math.sqrt(acc / (rows - 21)) if rows > 21 else 0.0
