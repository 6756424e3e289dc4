"""Pseudoinverses, null-space projectors and reduced null spaces (3.45)-(3.55).

For a task ``d = D u`` (3.45) with ``D`` of shape ``(m, n)``:

* over-determined or trade-off case (3.48)-(3.49): minimise
  ``½ ‖D u - d‖²_W + ½ ‖u‖²_Λ``, giving ``u = (DᵀWD + Λ)⁻¹ DᵀW d``;
* under-determined case (3.50)-(3.52): ``D⁺ = Dᵀ(DDᵀ)⁻¹`` and the projector
  ``N = I - D⁺D`` onto the null space of ``D``;
* reduced null space (3.53)-(3.55): ``N_red`` of shape ``(n, n - m)`` with ``D N_red = 0``,
  built from ``m`` independent columns ``D_sq`` and the rest ``D_rem`` as
  ``[-D_sq⁻¹ D_rem; I]`` (rows put back in the original column order).
"""

from __future__ import annotations

import numpy as np

from loco_drake.errors import ConfigError
from loco_drake.tools.validation import as_finite_array

#: Largest accepted condition number of a matrix that is inverted.
MAX_CONDITION = 1e12


def _as_task_matrix(d_matrix) -> np.ndarray:
    return as_finite_array("D", d_matrix, (None, None))


def _as_square(name: str, value, size: int) -> np.ndarray:
    """``None`` -> identity, scalar -> ``s I``, ``(size,)`` -> ``diag``, ``(size, size)`` as is."""
    if value is None:
        return np.eye(size)
    arr = as_finite_array(name, value)
    if arr.ndim == 0:
        return float(arr) * np.eye(size)
    if arr.shape == (size,):
        return np.diag(arr)
    if arr.shape == (size, size):
        if not np.allclose(arr, arr.T, rtol=1e-10, atol=1e-12 * np.abs(arr).max()):
            raise ConfigError(f"{name} must be symmetric")
        return arr
    raise ConfigError(f"{name} has shape {arr.shape}, expected (), ({size},) or ({size}, {size})")


def _solve_spd(name: str, matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve ``matrix x = rhs`` for symmetric positive definite ``matrix`` via Cholesky."""
    try:
        chol = np.linalg.cholesky(matrix)
    except np.linalg.LinAlgError as exc:
        raise ConfigError(f"{name} is singular or not positive definite") from exc
    diag = np.abs(np.diag(chol))
    cond = (diag.max() / diag.min()) ** 2 if diag.min() > 0.0 else np.inf
    if not cond <= MAX_CONDITION:
        raise ConfigError(f"{name} is ill-conditioned (condition estimate {cond:.3g})")
    return np.linalg.solve(chol.T, np.linalg.solve(chol, rhs))


def damped_pseudoinverse(d_matrix, weight=None, damping=None) -> np.ndarray:
    """Weighted damped pseudoinverse ``D# = (DᵀWD + Λ)⁻¹ DᵀW`` (3.49), shape ``(n, m)``.

    Args:
        d_matrix: Task matrix ``D`` ``(m, n)``.
        weight: Task weight ``W`` (SPD): ``None`` (identity), scalar, ``(m,)`` diagonal or
            ``(m, m)``.
        damping: Input damping ``Λ`` (PSD): ``None`` (zero), scalar, ``(n,)`` or ``(n, n)``.
            With ``Λ = 0`` this is the weighted left pseudoinverse and ``D`` needs full
            column rank.

    Raises:
        ConfigError: bad shapes, or ``DᵀWD + Λ`` singular / ill-conditioned.
    """
    d_matrix = _as_task_matrix(d_matrix)
    m, n = d_matrix.shape
    w = _as_square("weight", weight, m)
    lam = np.zeros((n, n)) if damping is None else _as_square("damping", damping, n)
    dtw = d_matrix.T @ w
    return _solve_spd("DᵀWD + Λ", dtw @ d_matrix + lam, dtw)


def damped_least_squares(d_matrix, d_des, weight=None, damping=None) -> np.ndarray:
    """Minimiser ``u* = D# d_des`` of ``½‖D u - d_des‖²_W + ½‖u‖²_Λ`` (3.48)-(3.49)."""
    d_matrix = _as_task_matrix(d_matrix)
    d_des = as_finite_array("d_des", d_des, (d_matrix.shape[0],))
    return damped_pseudoinverse(d_matrix, weight, damping) @ d_des


def left_pseudoinverse(d_matrix, weight=None) -> np.ndarray:
    """Weighted least-squares inverse ``(DᵀWD)⁻¹DᵀW`` for full column rank ``D`` (m >= n)."""
    return damped_pseudoinverse(d_matrix, weight, None)


def right_pseudoinverse(d_matrix) -> np.ndarray:
    """Minimum-norm inverse ``D⁺ = Dᵀ(DDᵀ)⁻¹`` (3.51) for full row rank ``D`` (m <= n).

    ``D D⁺ = I`` and ``D⁺ d`` is the smallest ``u`` with ``D u = d`` (3.50).
    """
    d_matrix = _as_task_matrix(d_matrix)
    return _solve_spd("D Dᵀ", d_matrix @ d_matrix.T, d_matrix).T


def null_space_projector(d_matrix) -> np.ndarray:
    """Projector ``N = I - D⁺D`` (3.52) onto the null space of full-row-rank ``D``; ``D N = 0``."""
    d_matrix = _as_task_matrix(d_matrix)
    return np.eye(d_matrix.shape[1]) - right_pseudoinverse(d_matrix) @ d_matrix


def independent_columns(d_matrix, columns=None) -> np.ndarray:
    """Indices of ``m`` linearly independent columns of ``D`` ``(m, n)``.

    Uses the first ``m`` columns when they are well conditioned (as in (3.53)), otherwise a
    greedy selection of the columns adding the most new direction (Gram-Schmidt).
    ``columns`` may be given explicitly; it is then checked.
    """
    d_matrix = _as_task_matrix(d_matrix)
    m, n = d_matrix.shape
    if m > n:
        raise ConfigError(f"D has shape {d_matrix.shape}; a null space needs m <= n")
    if columns is not None:
        idx = np.asarray(columns, dtype=int)
        if idx.shape != (m,) or len(set(idx.tolist())) != m or idx.min() < 0 or idx.max() >= n:
            raise ConfigError(f"columns={columns!r} must be {m} distinct indices in [0, {n})")
        _check_invertible(d_matrix[:, idx], idx)
        return idx
    first = np.arange(m)
    if np.linalg.cond(d_matrix[:, first]) <= MAX_CONDITION:
        return first
    return _greedy_columns(d_matrix)


def _greedy_columns(d_matrix: np.ndarray) -> np.ndarray:
    m, _ = d_matrix.shape
    residual = d_matrix.astype(float).copy()
    scale = max(np.abs(d_matrix).max(), 1e-300)
    chosen: list[int] = []
    for _ in range(m):
        norms = np.linalg.norm(residual, axis=0)
        norms[chosen] = -1.0
        j = int(np.argmax(norms))
        if norms[j] <= 1e-10 * scale:
            raise ConfigError(f"D (rank < {m}) has no {m} independent columns")
        u = residual[:, j] / norms[j]
        residual -= np.outer(u, u @ residual)
        chosen.append(j)
    idx = np.array(chosen)
    _check_invertible(d_matrix[:, idx], idx)
    return idx


def _check_invertible(square: np.ndarray, idx: np.ndarray) -> None:
    cond = np.linalg.cond(square)
    if not cond <= MAX_CONDITION:
        raise ConfigError(f"columns={idx.tolist()!r} of D are (nearly) dependent (cond {cond:.3g})")


def reduced_null_space(d_matrix, columns=None) -> np.ndarray:
    """Reduced null-space matrix ``N_red`` ``(n, n - m)`` with ``D N_red = 0`` (3.53)-(3.54).

    Rows of the chosen independent columns (see :func:`independent_columns`) hold
    ``-D_sq⁻¹ D_rem``; the remaining rows hold the identity, so ``N_red`` has full column
    rank and ``u = D⁺ d + N_red u_red`` (3.55) spans all solutions of ``D u = d`` with a
    non-redundant ``u_red`` of size ``n - m``.
    """
    d_matrix = _as_task_matrix(d_matrix)
    m, n = d_matrix.shape
    sq = independent_columns(d_matrix, columns)
    rem = np.setdiff1d(np.arange(n), sq)
    n_red = np.zeros((n, n - m))
    n_red[sq] = -np.linalg.solve(d_matrix[:, sq], d_matrix[:, rem])
    n_red[rem] = np.eye(n - m)
    return n_red
