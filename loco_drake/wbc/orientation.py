"""Compiled scalar path of the orientation tracking law used by the foot and torso tasks.

:func:`loco_drake.wbc.tasks.orientation_acceleration` composes the array functions of
``loco_drake.tools.quaternions`` (3.34)-(3.44); per controller tick that costs ~100 µs of
small-array overhead.  :func:`fast_orientation_acceleration` evaluates the same formulas
with the quaternion product instead of the 4x4 mapping matrices (``Z(a) b = a ⊗ b``,
``Z(a)ᵀ b = a* ⊗ b``, ``E(ζ) ω = ½ [0; ω] ⊗ ζ``) on scalars, compiled with numba; a test
checks that both agree to round-off.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_JIT = {"cache": True, "nogil": True}


@njit(**_JIT)
def _mul(a, b):
    """Quaternion product ``a ⊗ b`` (wxyz tuples)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


@njit(**_JIT)
def _conj(a):
    return (a[0], -a[1], -a[2], -a[3])


@njit(**_JIT)
def _rate(q, w):
    """``E(ζ) ω = ½ [0; ω] ⊗ ζ`` (3.41)."""
    r = _mul((0.0, w[0], w[1], w[2]), q)
    return (0.5 * r[0], 0.5 * r[1], 0.5 * r[2], 0.5 * r[3])


@njit(**_JIT)
def _rate_t(q, x):
    """``Eᵀ(ζ) x = ½ (-x₀ ε + η x_v + ε × x_v)`` (3x4 transpose of (3.40))."""
    eta, ex, ey, ez = q
    x0, xx, xy, xz = x
    return (0.5 * (-x0 * ex + eta * xx + ey * xz - ez * xy),
            0.5 * (-x0 * ey + eta * xy + ez * xx - ex * xz),
            0.5 * (-x0 * ez + eta * xz + ex * xy - ey * xx))


@njit(**_JIT)
def _lin(c1, a, c2, b):
    """``c1 a + c2 b`` for 4-tuples."""
    return (c1 * a[0] + c2 * b[0], c1 * a[1] + c2 * b[1], c1 * a[2] + c2 * b[2],
            c1 * a[3] + c2 * b[3])


@njit(**_JIT)
def _scale(c, a):
    return (c * a[0], c * a[1], c * a[2], c * a[3])


@njit(**_JIT)
def _tuple4(a):
    return (float(a[0]), float(a[1]), float(a[2]), float(a[3]))


@njit(**_JIT)
def _tuple3(a):
    return (float(a[0]), float(a[1]), float(a[2]))


@njit(**_JIT)
def _orientation_acceleration(quaternion, omega, quaternion_ref, omega_ref, omega_dot_ref,
                              kp, kd, delta_sq, out):
    q, w = _tuple4(quaternion), _tuple3(omega)
    qr, wr, wdr = _tuple4(quaternion_ref), _tuple3(omega_ref), _tuple3(omega_dot_ref)
    qd = _rate(q, w)
    qdr = _rate(qr, wr)
    qddr = _lin(1.0, _rate(qdr, wr), 1.0, _rate(qr, wdr))
    s = 1.0 if (qr[0] * q[0] + qr[1] * q[1] + qr[2] * q[2] + qr[3] * q[3]) >= 0.0 else -1.0
    q_rel = _scale(s, _mul(_conj(qr), q))
    qd_rel = _lin(s, _mul(_conj(qdr), q), s, _mul(_conj(qr), qd))
    # Regulation (3.31) of the relative quaternion towards [1, 0, 0, 0].
    c = q_rel[0]
    ref0 = 1.0
    if c < 0.0:
        ref0, c = -1.0, -c
    tangent = (ref0 - q_rel[0] * c, -q_rel[1] * c, -q_rel[2] * c, -q_rel[3] * c)
    norm = math.sqrt(tangent[0] ** 2 + tangent[1] ** 2 + tangent[2] ** 2 + tangent[3] ** 2
                     + delta_sq)
    arc = math.acos(min(c, 1.0))
    speed_sq = qd_rel[0] ** 2 + qd_rel[1] ** 2 + qd_rel[2] ** 2 + qd_rel[3] ** 2
    qdd_rel = _lin(1.0, _lin(-speed_sq, q_rel, kp * arc / norm, tangent), -kd, qd_rel)
    # (3.38): ζ̈ = Z_ref (ζ̈_rel - Z̈_refᵀ ζ - 2 Ż_refᵀ ζ̇), Z_ref = s Z(ζ_ref).
    inner = _lin(1.0, _lin(1.0, qdd_rel, -s, _mul(_conj(qddr), q)), -2.0 * s,
                 _mul(_conj(qdr), qd))
    qdd = _scale(s, _mul(qr, inner))
    # (3.42): ω̇ = 4 Eᵀ (ζ̈ - Ė ω), Ė = E(ζ̇).
    wd = _rate_t(q, _lin(1.0, qdd, -1.0, _rate(qd, w)))
    out[0] = 4.0 * wd[0]
    out[1] = 4.0 * wd[1]
    out[2] = 4.0 * wd[2]


def _array(a) -> np.ndarray:
    return a if isinstance(a, np.ndarray) and a.dtype == np.float64 else np.asarray(a, float)


def fast_orientation_acceleration(quaternion, omega, quaternion_ref, omega_ref, omega_dot_ref,
                                  kp: float, kd: float, delta_sq: float) -> np.ndarray:
    """``ω̇_des`` [rad/s²] of quaternion tracking (3.32)-(3.38) mapped by (3.42); same
    arguments as :func:`loco_drake.wbc.tasks.orientation_acceleration` with the gains
    ``kp`` [1/s²], ``kd`` [1/s], ``Δ²`` [-] spelled out."""
    out = np.empty(3)
    _orientation_acceleration(_array(quaternion), _array(omega), _array(quaternion_ref),
                              _array(omega_ref), _array(omega_dot_ref), float(kp), float(kd),
                              float(delta_sq), out)
    return out
