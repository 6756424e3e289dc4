"""Mass matrix, bias terms, frame Jacobians and their ``J̇ v`` of a kinematic tree, compiled.

The whole-body QP reads, every tick, the mass matrix ``M``, the bias ``n = C v - τ_g`` of
``M v̇ + C v = τ_g + B τ + Σ Jᵀ F`` (4.5)–(4.7), and for a handful of frames (sole corners,
sole frames, the torso) their Jacobians and bias accelerations ``J̇ v`` (4.18)–(4.23).  Drake
gives each with its own call on a plant Context (about twenty per tick).
:class:`TreeDynamics` evaluates all of them in two compiled calls, on the tree that
:class:`~loco_drake.tools.com_kinematics.CenterOfMassKinematics` reads from the plant, in
Drake's conventions (generalized velocities ``v``; the quaternion floating base has
``v = [ω_W; v_WBo]``).

Notation: spatial vectors in the world frame about the world origin (Featherstone's
"spatial" coordinates).  A twist ``V = (ω, u)`` has the velocity ``u + ω × p`` at a point
``p``; a joint's generalized velocity ``a`` contributes ``S_a v_a`` to its child's twist:

* revolute about world axis ``â`` through the joint origin ``o``: ``S = (â, o × â)``;
* prismatic along ``â``: ``S = (0, â)``;
* floating base, origin ``p_B``: ``ω_k`` has ``S = (e_k, p_B × e_k)``, ``v_k`` has
  ``S = (0, e_k)``.

Forward pass: ``V_i = V_λ + Σ S_a v_a``; the bias acceleration (``v̇ = 0``)
``Â_i = Â_λ + Σ (V_λ ×ₘ S_a) v_a``, and ``(0, v_WBo × ω)`` for the floating base, whose
``S`` moves with ``p_B``.  A body-fixed point ``p`` then has ``J̇ v = Â_v + Â_ω × p +
ω × (u + ω × p)`` (translational) and ``Â_ω`` (angular).

Spatial inertia about the origin of a body of mass ``m``, first moment ``s = m c`` and
rotational inertia ``J_O = I_cm - m [c]ₓ²`` maps a twist to the momentum
``(J_O ω + s × u, m u + ω × s)``; composite inertias are plain sums.
Mass matrix (composite rigid bodies): ``M_ab = S_bᵀ I^c_i S_a`` for ``a`` a joint of body
``i`` and ``b`` on the path from ``i`` to the root.  Bias (recursive Newton–Euler at
``v̇ = 0``, gravity as the base acceleration ``-g``): ``f_i = I_i (Â_i - (0, g)) + V_i ×_f
I_i V_i``, ``n_a = S_aᵀ Σ_{subtree} f``, plus the joints' viscous damping ``d v`` and the
actuators' reflected inertia on the diagonal of ``M``, as Drake's inverse dynamics with the
force elements' contribution has them.

Supported joints are those of :class:`CenterOfMassKinematics`, with a floating base only at
a root (its inboard frame the world's); anything else raises :class:`ConfigError` at
construction so that the caller can fall back to Drake.  A test checks every term against
Drake on random states of every bundled robot.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from loco_drake.errors import ConfigError
from loco_drake.tools.com_kinematics import (
    _FLOATING,
    _PRISMATIC,
    _REVOLUTE,
    _WELD,
    CenterOfMassKinematics,
    com_state_kernel,
)


@njit(cache=True, nogil=True)
def _cross3(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, nogil=True)
def _inertia_times(I, i, w0, w1, w2, u0, u1, u2):
    """``I_i (ω, u) = (J_O ω + s × u, m u + ω × s)`` for row ``i`` of the inertias ``I``
    (m, s, J_O row-major; module docstring)."""
    s0, s1, s2 = I[i, 1], I[i, 2], I[i, 3]
    k0, k1, k2 = _cross3(s0, s1, s2, u0, u1, u2)
    k0 += I[i, 4] * w0 + I[i, 5] * w1 + I[i, 6] * w2
    k1 += I[i, 7] * w0 + I[i, 8] * w1 + I[i, 9] * w2
    k2 += I[i, 10] * w0 + I[i, 11] * w1 + I[i, 12] * w2
    l0, l1, l2 = _cross3(w0, w1, w2, s0, s1, s2)
    m = I[i, 0]
    return k0, k1, k2, l0 + m * u0, l1 + m * u1, l2 + m * u2


@njit(cache=True, nogil=True)
def tree_dynamics_kernel(x, nq, parent, kind, R_MB, p_MB, axis, v_index, mass, com_B,
                         I_cm_B, gravity, damping, reflected, R_WB, p_WB, w_WB, v_WB,
                         S, V, A, Ic, F, M, bias, momentum):
    """``M`` (nv, nv), ``bias`` (nv) and the total spatial ``momentum`` (6, about the world
    origin) from the poses and velocities ``R_WB, p_WB, w_WB, v_WB`` that
    :func:`~loco_drake.tools.com_kinematics.com_state_kernel` left; fills the joint twists
    ``S`` (nv, 6), body twists ``V`` and bias accelerations ``A`` (n, 6) [(ω, u)], and uses
    ``Ic`` (n, 10: m, s, J_O row-major) and ``F`` (n, 6) as work (module docstring)."""
    n = parent.shape[0]
    nv = M.shape[0]
    for a in range(nv):
        for c in range(6):
            S[a, c] = 0.0
    for k in range(6):
        momentum[k] = 0.0
    R_WM, ax, o = np.empty((3, 3)), np.empty(3), np.empty(3)
    # forward: joint twists, body twists and bias accelerations, body inertias and forces
    for i in range(n):
        j = parent[i]
        t = kind[i]
        for c in range(6):
            V[i, c] = 0.0 if j < 0 else V[j, c]
            A[i, c] = 0.0 if j < 0 else A[j, c]
        if t == _REVOLUTE or t == _PRISMATIC:
            # joint axis in the world: R_WM axis (R_WM = R_WB R_MBᵀ), origin p_WM
            for r in range(3):
                for m in range(3):
                    R_WM[r, m] = (R_WB[i, r, 0] * R_MB[i, m, 0] + R_WB[i, r, 1] * R_MB[i, m, 1]
                                  + R_WB[i, r, 2] * R_MB[i, m, 2])
                ax[r] = R_WM[r, 0] * axis[i, 0] + R_WM[r, 1] * axis[i, 1] + R_WM[r, 2] * axis[i, 2]
            a = v_index[i]
            if t == _REVOLUTE:
                for r in range(3):
                    o[r] = p_WB[i, r] - (R_WM[r, 0] * p_MB[i, 0] + R_WM[r, 1] * p_MB[i, 1]
                                         + R_WM[r, 2] * p_MB[i, 2])
                u0, u1, u2 = _cross3(o[0], o[1], o[2], ax[0], ax[1], ax[2])
                S[a, 0], S[a, 1], S[a, 2] = ax[0], ax[1], ax[2]
                S[a, 3], S[a, 4], S[a, 5] = u0, u1, u2
            else:
                S[a, 3], S[a, 4], S[a, 5] = ax[0], ax[1], ax[2]
            qd = x[nq + a]
            if j >= 0:  # Â += (V_λ ×ₘ S) v_a; (ω, u) ×ₘ (w, z) = (ω × w, ω × z + u × w)
                w0, w1, w2 = V[j, 0], V[j, 1], V[j, 2]
                uu0, uu1, uu2 = V[j, 3], V[j, 4], V[j, 5]
                c0, c1, c2 = _cross3(w0, w1, w2, S[a, 0], S[a, 1], S[a, 2])
                d0, d1, d2 = _cross3(w0, w1, w2, S[a, 3], S[a, 4], S[a, 5])
                e0, e1, e2 = _cross3(uu0, uu1, uu2, S[a, 0], S[a, 1], S[a, 2])
                A[i, 0] += c0 * qd
                A[i, 1] += c1 * qd
                A[i, 2] += c2 * qd
                A[i, 3] += (d0 + e0) * qd
                A[i, 4] += (d1 + e1) * qd
                A[i, 5] += (d2 + e2) * qd
            for c in range(6):
                V[i, c] += S[a, c] * qd
        elif t == _FLOATING:
            a = v_index[i]
            pb0, pb1, pb2 = p_WB[i, 0], p_WB[i, 1], p_WB[i, 2]
            for k in range(3):
                S[a + k, k] = 1.0
                S[a + 3 + k, 3 + k] = 1.0
            # p_B × e_k
            S[a, 3], S[a, 4], S[a, 5] = 0.0, pb2, -pb1
            S[a + 1, 3], S[a + 1, 4], S[a + 1, 5] = -pb2, 0.0, pb0
            S[a + 2, 3], S[a + 2, 4], S[a + 2, 5] = pb1, -pb0, 0.0
            w0, w1, w2 = x[nq + a], x[nq + a + 1], x[nq + a + 2]
            vb0, vb1, vb2 = x[nq + a + 3], x[nq + a + 4], x[nq + a + 5]
            c0, c1, c2 = _cross3(pb0, pb1, pb2, w0, w1, w2)
            V[i, 0], V[i, 1], V[i, 2] = w0, w1, w2
            V[i, 3], V[i, 4], V[i, 5] = vb0 + c0, vb1 + c1, vb2 + c2
            d0, d1, d2 = _cross3(vb0, vb1, vb2, w0, w1, w2)
            A[i, 0], A[i, 1], A[i, 2] = 0.0, 0.0, 0.0
            A[i, 3], A[i, 4], A[i, 5] = d0, d1, d2
        # body inertia about the world origin: m, s = m c, J_O = R I_cm Rᵀ - m [c]ₓ²
        mi = mass[i]
        c0 = p_WB[i, 0] + R_WB[i, 0, 0] * com_B[i, 0] + R_WB[i, 0, 1] * com_B[i, 1] + R_WB[i, 0, 2] * com_B[i, 2]
        c1 = p_WB[i, 1] + R_WB[i, 1, 0] * com_B[i, 0] + R_WB[i, 1, 1] * com_B[i, 1] + R_WB[i, 1, 2] * com_B[i, 2]
        c2 = p_WB[i, 2] + R_WB[i, 2, 0] * com_B[i, 0] + R_WB[i, 2, 1] * com_B[i, 1] + R_WB[i, 2, 2] * com_B[i, 2]
        Ic[i, 0] = mi
        Ic[i, 1], Ic[i, 2], Ic[i, 3] = mi * c0, mi * c1, mi * c2
        cc = c0 * c0 + c1 * c1 + c2 * c2
        cv = (c0, c1, c2)
        for r in range(3):
            for s in range(3):
                acc = 0.0
                for m in range(3):
                    RI = (R_WB[i, r, 0] * I_cm_B[i, 0, m] + R_WB[i, r, 1] * I_cm_B[i, 1, m]
                          + R_WB[i, r, 2] * I_cm_B[i, 2, m])
                    acc += RI * R_WB[i, s, m]
                # -m [c]ₓ² = m (|c|² 1 - c cᵀ)
                acc += mi * ((cc if r == s else 0.0) - cv[r] * cv[s])
                Ic[i, 4 + 3 * r + s] = acc
        # momentum h = I V and force f = I (Â + a0) + V ×_f h, a0 = (0, -g_vec) = (0, 0, 0, 0, 0, g)
        w0, w1, w2 = V[i, 0], V[i, 1], V[i, 2]
        u0, u1, u2 = V[i, 3], V[i, 4], V[i, 5]
        k0, k1, k2, l0, l1, l2 = _inertia_times(Ic, i, w0, w1, w2, u0, u1, u2)
        momentum[0] += k0
        momentum[1] += k1
        momentum[2] += k2
        momentum[3] += l0
        momentum[4] += l1
        momentum[5] += l2
        fk0, fk1, fk2, fl0, fl1, fl2 = _inertia_times(Ic, i, A[i, 0], A[i, 1], A[i, 2],
                                                      A[i, 3], A[i, 4], A[i, 5] + gravity)
        # (ω, u) ×_f (k, l) = (ω × k + u × l, ω × l)
        x0, x1, x2 = _cross3(w0, w1, w2, k0, k1, k2)
        y0, y1, y2 = _cross3(u0, u1, u2, l0, l1, l2)
        z0, z1, z2 = _cross3(w0, w1, w2, l0, l1, l2)
        F[i, 0], F[i, 1], F[i, 2] = fk0 + x0 + y0, fk1 + x1 + y1, fk2 + x2 + y2
        F[i, 3], F[i, 4], F[i, 5] = fl0 + z0, fl1 + z1, fl2 + z2
    # backward: composite inertias and forces, bias and mass matrix
    for a in range(nv):
        bias[a] = damping[a] * x[nq + a]
        for b in range(nv):
            M[a, b] = 0.0
    Fa = np.empty(6)
    for i in range(n - 1, -1, -1):
        t = kind[i]
        if t != _WELD:
            a0 = v_index[i]
            na = 6 if t == _FLOATING else 1
            for a in range(a0, a0 + na):
                bias[a] += (S[a, 0] * F[i, 0] + S[a, 1] * F[i, 1] + S[a, 2] * F[i, 2]
                            + S[a, 3] * F[i, 3] + S[a, 4] * F[i, 4] + S[a, 5] * F[i, 5])
                # Fa = I^c_i S_a
                Fa[0], Fa[1], Fa[2], Fa[3], Fa[4], Fa[5] = _inertia_times(
                    Ic, i, S[a, 0], S[a, 1], S[a, 2], S[a, 3], S[a, 4], S[a, 5])
                # down the path to the root: M_ab = S_b · Fa
                j = i
                while j >= 0:
                    tj = kind[j]
                    if tj != _WELD:
                        b0 = v_index[j]
                        nb = 6 if tj == _FLOATING else 1
                        for b in range(b0, b0 + nb):
                            if j == i and b > a:
                                continue
                            val = (S[b, 0] * Fa[0] + S[b, 1] * Fa[1] + S[b, 2] * Fa[2]
                                   + S[b, 3] * Fa[3] + S[b, 4] * Fa[4] + S[b, 5] * Fa[5])
                            M[a, b] = val
                            M[b, a] = val
                    j = parent[j]
        j = parent[i]
        if j >= 0:
            for c in range(6):
                F[j, c] += F[i, c]
            for c in range(13):
                Ic[j, c] += Ic[i, c]
    for a in range(nv):
        M[a, a] += reflected[a]


@njit(cache=True, nogil=True)
def frame_terms_kernel(S, ancestors, V, A, R_WB, p_WB, point_body, p_B, J, bias, p_W):
    """For each point ``k`` fixed on body ``point_body[k]`` at ``p_B[k]`` (body frame): its
    world position ``p_W[k]``, spatial Jacobian ``J[k]`` (6, nv: angular rows, then
    translational) and bias acceleration ``bias[k] = J̇ v`` (6) (module docstring);
    ``ancestors`` (n, nv) marks the velocities that move each body."""
    nv = S.shape[0]
    for k in range(point_body.shape[0]):
        i = point_body[k]
        p0 = p_WB[i, 0] + R_WB[i, 0, 0] * p_B[k, 0] + R_WB[i, 0, 1] * p_B[k, 1] + R_WB[i, 0, 2] * p_B[k, 2]
        p1 = p_WB[i, 1] + R_WB[i, 1, 0] * p_B[k, 0] + R_WB[i, 1, 1] * p_B[k, 1] + R_WB[i, 1, 2] * p_B[k, 2]
        p2 = p_WB[i, 2] + R_WB[i, 2, 0] * p_B[k, 0] + R_WB[i, 2, 1] * p_B[k, 1] + R_WB[i, 2, 2] * p_B[k, 2]
        p_W[k, 0], p_W[k, 1], p_W[k, 2] = p0, p1, p2
        for a in range(nv):
            if ancestors[i, a]:
                w0, w1, w2 = S[a, 0], S[a, 1], S[a, 2]
                c0, c1, c2 = _cross3(w0, w1, w2, p0, p1, p2)
                J[k, 0, a], J[k, 1, a], J[k, 2, a] = w0, w1, w2
                J[k, 3, a], J[k, 4, a], J[k, 5, a] = S[a, 3] + c0, S[a, 4] + c1, S[a, 5] + c2
            else:
                for r in range(6):
                    J[k, r, a] = 0.0
        w0, w1, w2 = V[i, 0], V[i, 1], V[i, 2]
        c0, c1, c2 = _cross3(w0, w1, w2, p0, p1, p2)
        vp0, vp1, vp2 = V[i, 3] + c0, V[i, 4] + c1, V[i, 5] + c2
        d0, d1, d2 = _cross3(A[i, 0], A[i, 1], A[i, 2], p0, p1, p2)
        e0, e1, e2 = _cross3(w0, w1, w2, vp0, vp1, vp2)
        bias[k, 0], bias[k, 1], bias[k, 2] = A[i, 0], A[i, 1], A[i, 2]
        bias[k, 3], bias[k, 4], bias[k, 5] = A[i, 3] + d0 + e0, A[i, 4] + d1 + e1, A[i, 5] + d2 + e2


@njit(cache=True, nogil=True)
def frame_quaternions_kernel(R_WB, frame_body, R_BF, out):
    """``out[k]``: the unit quaternion ``[w, x, y, z]`` (``w ≥ 0``) of ``R_WB[frame_body[k]]
    R_BF[k]``, by Shepperd's method (as Drake's ``RotationMatrix.ToQuaternion``)."""
    R = np.empty((3, 3))
    for k in range(frame_body.shape[0]):
        i = frame_body[k]
        for r in range(3):
            for c in range(3):
                R[r, c] = (R_WB[i, r, 0] * R_BF[k, 0, c] + R_WB[i, r, 1] * R_BF[k, 1, c]
                           + R_WB[i, r, 2] * R_BF[k, 2, c])
        trace = R[0, 0] + R[1, 1] + R[2, 2]
        if trace >= R[0, 0] and trace >= R[1, 1] and trace >= R[2, 2]:
            w = 0.5 * np.sqrt(1.0 + trace)
            f = 0.25 / w
            qw, qx, qy, qz = w, (R[2, 1] - R[1, 2]) * f, (R[0, 2] - R[2, 0]) * f, \
                (R[1, 0] - R[0, 1]) * f
        elif R[0, 0] >= R[1, 1] and R[0, 0] >= R[2, 2]:
            x = 0.5 * np.sqrt(1.0 + 2.0 * R[0, 0] - trace)
            f = 0.25 / x
            qw, qx, qy, qz = (R[2, 1] - R[1, 2]) * f, x, (R[0, 1] + R[1, 0]) * f, \
                (R[0, 2] + R[2, 0]) * f
        elif R[1, 1] >= R[2, 2]:
            y = 0.5 * np.sqrt(1.0 + 2.0 * R[1, 1] - trace)
            f = 0.25 / y
            qw, qx, qy, qz = (R[0, 2] - R[2, 0]) * f, (R[0, 1] + R[1, 0]) * f, y, \
                (R[1, 2] + R[2, 1]) * f
        else:
            z = 0.5 * np.sqrt(1.0 + 2.0 * R[2, 2] - trace)
            f = 0.25 / z
            qw, qx, qy, qz = (R[1, 0] - R[0, 1]) * f, (R[0, 2] + R[2, 0]) * f, \
                (R[1, 2] + R[2, 1]) * f, z
        norm = np.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
        if qw < 0.0:
            norm = -norm
        out[k, 0], out[k, 1], out[k, 2], out[k, 3] = qw / norm, qx / norm, qy / norm, qz / norm


class TreeDynamics:
    """Dynamics and frame kinematics of ``model_instance`` of ``plant``, compiled.

    Args:
        plant: a finalized ``MultibodyPlant`` whose generalized velocities are the
            instance's only (the controller's robot-alone plant).
        model_instance: the robot.
        frames: ``(body name, points (P, 3) in the body frame)`` pairs; :meth:`update` fills
            :attr:`frame_jacobians` (ΣP, 6, nv), :attr:`frame_bias` (ΣP, 6) and
            :attr:`frame_positions` (ΣP, 3) for the points in this order.
        orientations: ``(body name, R_BF (3, 3))`` pairs; :meth:`update` fills
            :attr:`frame_quaternions` (one ``[w, x, y, z]`` row each, ``w ≥ 0``) of ``R_WF``.

    Raises:
        ConfigError: a joint or tree the kernels do not cover (see the module docstring).

    After :meth:`update`: ``M`` (nv, nv), ``bias`` (nv), ``com`` (3), ``com_velocity``
    (3), ``momentum`` (6, about the world origin), ``body_rotation(i)``; arrays are
    overwritten by the next call.
    """

    def __init__(self, plant, model_instance, frames, orientations=()) -> None:
        if plant.num_velocities() != plant.num_velocities(model_instance):
            raise ConfigError("TreeDynamics needs a plant of the robot alone")
        tree = CenterOfMassKinematics(plant, model_instance)
        self._tree = tree
        self.num_positions, self.num_velocities = tree.num_positions, tree.num_velocities
        n, nv = len(tree._parent), tree.num_velocities
        bodies = tree.body_indices
        self._I_cm = np.zeros((n, 3, 3))
        for i, b in enumerate(bodies):
            body = plant.get_body(b)
            c = body.default_com()
            I_Bo = body.default_rotational_inertia().CopyToFullMatrix3()
            cx = np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])
            self._I_cm[i] = I_Bo + body.default_mass() * cx @ cx  # I_Bo = I_cm - m [c]ₓ²
        for i in np.flatnonzero(tree._kind == _FLOATING):
            if tree._parent[i] >= 0 or not (np.allclose(tree._R_PF[i], np.eye(3))
                                              and np.allclose(tree._p_PF[i], 0.0)
                                              and np.allclose(tree._R_MB[i], np.eye(3))
                                              and np.allclose(tree._p_MB[i], 0.0)):
                raise ConfigError("a floating joint must join a root body's frame to the world")
        self._damping = np.zeros(nv)
        self._reflected = np.zeros(nv)
        for index in plant.GetJointIndices(model_instance):
            joint = plant.get_joint(index)
            if joint.num_velocities() > 0:
                d = np.asarray(joint.default_damping_vector(), dtype=float)
                self._damping[joint.velocity_start():joint.velocity_start() + len(d)] = d
        for index in plant.GetJointActuatorIndices(model_instance):
            actuator = plant.get_joint_actuator(index)
            self._reflected[actuator.joint().velocity_start()] += \
                actuator.default_reflected_inertia()
        self._ancestors = np.zeros((n, nv), dtype=np.bool_)
        for i in range(n):
            j = i
            while j >= 0:
                kind = tree._kind[j]
                if kind != _WELD:
                    a = tree._v_index[j]
                    self._ancestors[i, a:a + (6 if kind == _FLOATING else 1)] = True
                j = tree._parent[j]
        slot = {plant.get_body(b).name(): i for i, b in enumerate(bodies)}
        point_body, points = [], []
        for name, P in frames:
            if name not in slot:
                raise ConfigError(f"frame body {name!r} is not a body of the model instance")
            P = np.asarray(P, dtype=float).reshape(-1, 3)
            point_body += [slot[name]] * len(P)
            points.append(P)
        self._point_body = np.array(point_body, dtype=np.int64)
        for name, _ in orientations:
            if name not in slot:
                raise ConfigError(f"frame body {name!r} is not a body of the model instance")
        self._frame_body = np.array([slot[name] for name, _ in orientations], dtype=np.int64)
        self._R_BF = np.array([np.asarray(R, dtype=float) for _, R in orientations]
                              ).reshape(-1, 3, 3)
        self.frame_quaternions = np.zeros((len(self._frame_body), 4))
        self._points = np.concatenate(points) if points else np.zeros((0, 3))
        self._gravity = float(-plant.gravity_field().gravity_vector()[2])
        if not np.allclose(plant.gravity_field().gravity_vector()[:2], 0.0):
            raise ConfigError("TreeDynamics needs gravity along -z")
        self.M = np.zeros((nv, nv))
        self.bias = np.zeros(nv)
        self.momentum = np.zeros(6)
        self._S = np.zeros((nv, 6))
        self._V, self._A = np.zeros((n, 6)), np.zeros((n, 6))
        self._Ic, self._F = np.zeros((n, 13)), np.zeros((n, 6))
        k = len(self._point_body)
        self.frame_jacobians = np.zeros((k, 6, nv))
        self.frame_bias = np.zeros((k, 6))
        self.frame_positions = np.zeros((k, 3))
        self._com_state = np.zeros(6)
        self._x = np.zeros(self.num_positions + nv)
        #: ``q`` and ``v`` of the last :meth:`update` (views of one state array).
        self.q, self.v = self._x[:self.num_positions], self._x[self.num_positions:]

    @property
    def com(self) -> np.ndarray:
        """CoM position [m] at the last :meth:`update`."""
        return self._com_state[:3]

    @property
    def com_velocity(self) -> np.ndarray:
        """CoM velocity [m/s] at the last :meth:`update`."""
        return self._com_state[3:]

    def update(self, q: np.ndarray, v: np.ndarray) -> None:
        """Evaluate every term at ``q`` [rad, m] and ``v`` [rad/s, m/s] (the instance's)."""
        t = self._tree
        x = self._x
        nq = self.num_positions
        self.q[:] = q
        self.v[:] = v
        R_WB, p_WB, w_WB, v_WB = t._work
        com_state_kernel(x, nq, t._parent, t._kind, t._R_PF, t._p_PF, t._R_MB, t._p_MB,
                         t._axis, t._q_index, t._v_index, t._mass, t._com, R_WB, p_WB, w_WB,
                         v_WB, self._com_state)
        tree_dynamics_kernel(x, nq, t._parent, t._kind, t._R_MB, t._p_MB, t._axis,
                             t._v_index, t._mass, t._com, self._I_cm, self._gravity,
                             self._damping, self._reflected, R_WB, p_WB, w_WB, v_WB,
                             self._S, self._V, self._A, self._Ic, self._F, self.M, self.bias,
                             self.momentum)
        frame_terms_kernel(self._S, self._ancestors, self._V, self._A, R_WB, p_WB,
                           self._point_body, self._points, self.frame_jacobians,
                           self.frame_bias, self.frame_positions)
        frame_quaternions_kernel(R_WB, self._frame_body, self._R_BF, self.frame_quaternions)

    def angular_momentum_about_com(self) -> np.ndarray:
        """Angular momentum [kg m²/s] about the CoM: ``k_O - c × l``."""
        k0, k1, k2, l0, l1, l2 = self.momentum.tolist()
        c0, c1, c2 = self._com_state[:3].tolist()
        return np.array([k0 - (c1 * l2 - c2 * l1), k1 - (c2 * l0 - c0 * l2),
                         k2 - (c0 * l1 - c1 * l0)])
