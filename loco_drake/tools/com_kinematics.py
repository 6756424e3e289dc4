"""Centre-of-mass position and velocity of a kinematic tree, compiled.

The walking and running planners and the disturbance observer read the CoM state
``[x; ẋ]`` of the robot every control tick.  Drake computes it with
``CalcCenterOfMassPositionInWorld`` and ``CalcCenterOfMassTranslationalVelocityInWorld``
on a scratch Context (three calls that set the state and run the position and velocity
kinematics of every body).  :class:`CenterOfMassKinematics` reads the tree of one model
instance from a finalized ``MultibodyPlant`` once (the joint frames, axes, masses and CoM
offsets) and evaluates the same forward kinematics in one compiled call:

    ``X_WB = X_WP X_PF X_FM(q) X_MB``,
    ``ω_WB = ω_WP + R_WF ω_FM``,
    ``v_WBo = v_WPo + ω_WP × p_PoBo + R_WF v_FMo + (R_WF ω_FM) × p_MoBo``,

and the mass-weighted sums ``x = Σ m_i p_WBcm_i / m``, ``ẋ = Σ m_i v_WBcm_i / m`` with
``v_WBcm = v_WBo + ω_WB × R_WB p_BoBcm``.

Joints supported: weld, revolute, prismatic and the quaternion floating joint (Drake's
automatic floating base); any other joint type raises :class:`ConfigError` at
construction, so a caller can fall back to Drake.  Masses and CoM offsets are the plant's
default parameters.  A test checks the result against Drake on random states.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from loco_drake.errors import ConfigError

_WELD, _REVOLUTE, _PRISMATIC, _FLOATING = 0, 1, 2, 3
_JOINT_TYPES = {"weld": _WELD, "revolute": _REVOLUTE, "prismatic": _PRISMATIC,
                "quaternion_floating": _FLOATING}


@njit(cache=True, nogil=True)
def _cross(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True, nogil=True)
def com_state_kernel(x, nq, parent, kind, R_PF, p_PF, R_MB, p_MB, axis, q_index, v_index,
                     mass, com_B, R_WB, p_WB, w_WB, v_WB, out):
    """``out = [x_com; ẋ_com]`` (6) of the tree in ``x = [q; v]``; ``R_WB``, ``p_WB``,
    ``w_WB``, ``v_WB`` are (n, 3, 3) and (n, 3) work arrays filled body by body (bodies in
    topological order, ``parent[i] < i`` or -1 for the world)."""
    n = parent.shape[0]
    R_FM = np.empty((3, 3))
    R_WF = np.empty((3, 3))
    R_WM = np.empty((3, 3))
    p_WF = np.empty(3)
    w_FM = np.empty(3)
    v_FM = np.empty(3)
    tmp = np.empty(3)
    tmp2 = np.empty(3)
    for k in range(6):
        out[k] = 0.0
    total = 0.0
    for i in range(n):
        j = parent[i]
        # pose and velocity of the parent body (world: identity, at rest)
        for r in range(3):
            for c in range(3):
                R_FM[r, c] = 1.0 if r == c else 0.0
            w_FM[r] = 0.0
            v_FM[r] = 0.0
        p_FM0, p_FM1, p_FM2 = 0.0, 0.0, 0.0
        t = kind[i]
        if t == _REVOLUTE:
            th = x[q_index[i]]
            qd = x[nq + v_index[i]]
            ux, uy, uz = axis[i, 0], axis[i, 1], axis[i, 2]
            c, s = np.cos(th), np.sin(th)
            C = 1.0 - c
            R_FM[0, 0] = c + ux * ux * C
            R_FM[0, 1] = ux * uy * C - uz * s
            R_FM[0, 2] = ux * uz * C + uy * s
            R_FM[1, 0] = uy * ux * C + uz * s
            R_FM[1, 1] = c + uy * uy * C
            R_FM[1, 2] = uy * uz * C - ux * s
            R_FM[2, 0] = uz * ux * C - uy * s
            R_FM[2, 1] = uz * uy * C + ux * s
            R_FM[2, 2] = c + uz * uz * C
            w_FM[0], w_FM[1], w_FM[2] = ux * qd, uy * qd, uz * qd
        elif t == _PRISMATIC:
            d = x[q_index[i]]
            dd = x[nq + v_index[i]]
            p_FM0, p_FM1, p_FM2 = axis[i, 0] * d, axis[i, 1] * d, axis[i, 2] * d
            v_FM[0], v_FM[1], v_FM[2] = axis[i, 0] * dd, axis[i, 1] * dd, axis[i, 2] * dd
        elif t == _FLOATING:
            k0 = q_index[i]
            qw, qx, qy, qz = x[k0], x[k0 + 1], x[k0 + 2], x[k0 + 3]
            norm = np.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
            qw, qx, qy, qz = qw / norm, qx / norm, qy / norm, qz / norm
            R_FM[0, 0] = 1.0 - 2.0 * (qy * qy + qz * qz)
            R_FM[0, 1] = 2.0 * (qx * qy - qw * qz)
            R_FM[0, 2] = 2.0 * (qx * qz + qw * qy)
            R_FM[1, 0] = 2.0 * (qx * qy + qw * qz)
            R_FM[1, 1] = 1.0 - 2.0 * (qx * qx + qz * qz)
            R_FM[1, 2] = 2.0 * (qy * qz - qw * qx)
            R_FM[2, 0] = 2.0 * (qx * qz - qw * qy)
            R_FM[2, 1] = 2.0 * (qy * qz + qw * qx)
            R_FM[2, 2] = 1.0 - 2.0 * (qx * qx + qy * qy)
            p_FM0, p_FM1, p_FM2 = x[k0 + 4], x[k0 + 5], x[k0 + 6]
            v0 = nq + v_index[i]
            for r in range(3):
                w_FM[r] = x[v0 + r]
                v_FM[r] = x[v0 + 3 + r]
        # F in the world: X_WF = X_WP X_PF
        for r in range(3):
            for c in range(3):
                acc = 0.0
                if j < 0:
                    acc = R_PF[i, r, c]
                else:
                    for m in range(3):
                        acc += R_WB[j, r, m] * R_PF[i, m, c]
                R_WF[r, c] = acc
            if j < 0:
                p_WF[r] = p_PF[i, r]
            else:
                acc = p_WB[j, r]
                for m in range(3):
                    acc += R_WB[j, r, m] * p_PF[i, m]
                p_WF[r] = acc
        # M in the world: X_WM = X_WF X_FM; then B: X_WB = X_WM X_MB
        for r in range(3):
            for c in range(3):
                R_WM[r, c] = (R_WF[r, 0] * R_FM[0, c] + R_WF[r, 1] * R_FM[1, c]
                              + R_WF[r, 2] * R_FM[2, c])
        p_WM0 = p_WF[0] + R_WF[0, 0] * p_FM0 + R_WF[0, 1] * p_FM1 + R_WF[0, 2] * p_FM2
        p_WM1 = p_WF[1] + R_WF[1, 0] * p_FM0 + R_WF[1, 1] * p_FM1 + R_WF[1, 2] * p_FM2
        p_WM2 = p_WF[2] + R_WF[2, 0] * p_FM0 + R_WF[2, 1] * p_FM1 + R_WF[2, 2] * p_FM2
        for r in range(3):
            for c in range(3):
                R_WB[i, r, c] = (R_WM[r, 0] * R_MB[i, 0, c] + R_WM[r, 1] * R_MB[i, 1, c]
                                 + R_WM[r, 2] * R_MB[i, 2, c])
        p_WB[i, 0] = p_WM0 + R_WM[0, 0] * p_MB[i, 0] + R_WM[0, 1] * p_MB[i, 1] + R_WM[0, 2] * p_MB[i, 2]
        p_WB[i, 1] = p_WM1 + R_WM[1, 0] * p_MB[i, 0] + R_WM[1, 1] * p_MB[i, 1] + R_WM[1, 2] * p_MB[i, 2]
        p_WB[i, 2] = p_WM2 + R_WM[2, 0] * p_MB[i, 0] + R_WM[2, 1] * p_MB[i, 1] + R_WM[2, 2] * p_MB[i, 2]
        # velocities: relative ω and v of M in F, re-expressed in the world
        for r in range(3):
            tmp[r] = R_WF[r, 0] * w_FM[0] + R_WF[r, 1] * w_FM[1] + R_WF[r, 2] * w_FM[2]
            tmp2[r] = R_WF[r, 0] * v_FM[0] + R_WF[r, 1] * v_FM[1] + R_WF[r, 2] * v_FM[2]
        # v_WBo = v_WPo + ω_WP × (p_WBo - p_WPo) + v_rel + ω_rel × (p_WBo - p_WMo)
        d_rel0, d_rel1, d_rel2 = p_WB[i, 0] - p_WM0, p_WB[i, 1] - p_WM1, p_WB[i, 2] - p_WM2
        v0_ = tmp2[0] + tmp[1] * d_rel2 - tmp[2] * d_rel1
        v1_ = tmp2[1] + tmp[2] * d_rel0 - tmp[0] * d_rel2
        v2_ = tmp2[2] + tmp[0] * d_rel1 - tmp[1] * d_rel0
        if j < 0:
            w_WB[i, 0], w_WB[i, 1], w_WB[i, 2] = tmp[0], tmp[1], tmp[2]
            v_WB[i, 0], v_WB[i, 1], v_WB[i, 2] = v0_, v1_, v2_
        else:
            wp0, wp1, wp2 = w_WB[j, 0], w_WB[j, 1], w_WB[j, 2]
            d0, d1, d2 = p_WB[i, 0] - p_WB[j, 0], p_WB[i, 1] - p_WB[j, 1], p_WB[i, 2] - p_WB[j, 2]
            w_WB[i, 0], w_WB[i, 1], w_WB[i, 2] = wp0 + tmp[0], wp1 + tmp[1], wp2 + tmp[2]
            v_WB[i, 0] = v_WB[j, 0] + wp1 * d2 - wp2 * d1 + v0_
            v_WB[i, 1] = v_WB[j, 1] + wp2 * d0 - wp0 * d2 + v1_
            v_WB[i, 2] = v_WB[j, 2] + wp0 * d1 - wp1 * d0 + v2_
        # this body's CoM
        mi = mass[i]
        if mi != 0.0:
            for r in range(3):
                tmp[r] = (R_WB[i, r, 0] * com_B[i, 0] + R_WB[i, r, 1] * com_B[i, 1]
                          + R_WB[i, r, 2] * com_B[i, 2])
            w0, w1, w2 = w_WB[i, 0], w_WB[i, 1], w_WB[i, 2]
            out[0] += mi * (p_WB[i, 0] + tmp[0])
            out[1] += mi * (p_WB[i, 1] + tmp[1])
            out[2] += mi * (p_WB[i, 2] + tmp[2])
            out[3] += mi * (v_WB[i, 0] + w1 * tmp[2] - w2 * tmp[1])
            out[4] += mi * (v_WB[i, 1] + w2 * tmp[0] - w0 * tmp[2])
            out[5] += mi * (v_WB[i, 2] + w0 * tmp[1] - w1 * tmp[0])
            total += mi
    for k in range(6):
        out[k] /= total


def inboard_joints(plant, model_instance) -> dict:
    """``{body index: joint}``: the joint of ``model_instance`` that ends on each body (its
    inboard joint); a root body of the instance is absent."""
    return {plant.get_joint(j).child_body().index(): plant.get_joint(j)
            for j in plant.GetJointIndices(model_instance)}


class CenterOfMassKinematics:
    """CoM position and velocity of ``model_instance`` of ``plant`` from its state ``[q; v]``
    (the instance's positions and velocities, as ``plant.get_state_output_port(instance)``
    gives them), in one compiled call (module docstring).

    Args:
        plant: a finalized ``MultibodyPlant``.
        model_instance: the robot's instance; its bodies must form trees whose roots are
            attached to the world.

    Raises:
        ConfigError: a joint type other than weld, revolute, prismatic or quaternion
            floating, or an instance without mass.
    """

    def __init__(self, plant, model_instance) -> None:
        if not plant.is_finalized():
            raise ConfigError("plant must be finalized before CenterOfMassKinematics")
        nq_all, nv_all = plant.num_positions(), plant.num_velocities()
        q_map = np.full(nq_all, -1, dtype=np.int64)
        v_map = np.full(nv_all, -1, dtype=np.int64)
        q_map[plant.GetPositionsFromArray(model_instance, np.arange(nq_all, dtype=float))
              .astype(np.int64)] = np.arange(plant.num_positions(model_instance))
        v_map[plant.GetVelocitiesFromArray(model_instance, np.arange(nv_all, dtype=float))
              .astype(np.int64)] = np.arange(plant.num_velocities(model_instance))
        self.num_positions = plant.num_positions(model_instance)
        self.num_velocities = plant.num_velocities(model_instance)
        world = plant.world_body().index()
        joints = inboard_joints(plant, model_instance)
        bodies = list(plant.GetBodyIndices(model_instance))
        order, placed = [], {world}
        while len(order) < len(bodies):  # parents before children
            progressed = False
            for b in bodies:
                if b in placed:
                    continue
                joint = joints.get(b)
                if joint is None:
                    raise ConfigError(f"body {plant.get_body(b).name()!r} has no inboard joint "
                                      "in its model instance")
                if joint.parent_body().index() in placed:
                    order.append(b)
                    placed.add(b)
                    progressed = True
            if not progressed:
                raise ConfigError("the model instance's bodies do not hang from the world")
        n = len(order)
        #: The instance's body indices in the tree's (topological) order.
        self.body_indices = list(order)
        slot = {b: i for i, b in enumerate(order)}
        self._parent = np.full(n, -1, dtype=np.int64)
        self._kind = np.zeros(n, dtype=np.int64)
        self._R_PF, self._p_PF = np.zeros((n, 3, 3)), np.zeros((n, 3))
        self._R_MB, self._p_MB = np.zeros((n, 3, 3)), np.zeros((n, 3))
        self._axis = np.zeros((n, 3))
        self._q_index = np.zeros(n, dtype=np.int64)
        self._v_index = np.zeros(n, dtype=np.int64)
        self._mass, self._com = np.zeros(n), np.zeros((n, 3))
        for i, b in enumerate(order):
            joint, body = joints[b], plant.get_body(b)
            name = joint.type_name()
            if name not in _JOINT_TYPES:
                raise ConfigError(f"joint {joint.name()!r} of type {name!r} is not supported "
                                  f"(supported: {sorted(_JOINT_TYPES)})")
            kind = _JOINT_TYPES[name]
            parent = joint.parent_body().index()
            self._parent[i] = -1 if parent == world else slot[parent]
            X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
            X_MB = joint.frame_on_child().GetFixedPoseInBodyFrame().inverse()
            if kind == _WELD:  # fold the fixed X_FM into the parent side
                X_PF = X_PF.multiply(joint.X_FM())
            self._R_PF[i], self._p_PF[i] = X_PF.rotation().matrix(), X_PF.translation()
            self._R_MB[i], self._p_MB[i] = X_MB.rotation().matrix(), X_MB.translation()
            self._kind[i] = kind
            if kind == _REVOLUTE:
                self._axis[i] = joint.revolute_axis()
            elif kind == _PRISMATIC:
                self._axis[i] = joint.translation_axis()
            if kind != _WELD:
                self._q_index[i] = q_map[joint.position_start()]
                self._v_index[i] = v_map[joint.velocity_start()]
            self._mass[i] = body.default_mass()
            self._com[i] = body.default_com()
        if not self._mass.sum() > 0.0:
            raise ConfigError("the model instance has no mass")
        self.mass = float(self._mass.sum())
        self._work = (np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3)))
        self._out = np.empty(6)
        self._state_shape = (self.num_positions + self.num_velocities,)

    def com_state(self, state, out=None) -> np.ndarray:
        """``[x; ẋ]`` (6) [m, m/s] of the CoM in the world for ``state = [q; v]``.

        Writes into ``out`` (6) if given, else into an internal buffer that the next call
        overwrites.  A ``state`` or ``out`` of the wrong size raises :class:`ConfigError`
        (the compiled kernel does not check its indices)."""
        out = self._out if out is None else out
        state = np.asarray(state, dtype=np.float64)
        if state.shape != self._state_shape:
            raise ConfigError(f"state has shape {state.shape}, expected {self._state_shape} "
                              "([q; v] of the model instance)")
        if out.shape != (6,):
            raise ConfigError(f"out has shape {out.shape}, expected (6,)")
        com_state_kernel(state, self.num_positions,
                         self._parent, self._kind, self._R_PF, self._p_PF, self._R_MB,
                         self._p_MB, self._axis, self._q_index, self._v_index, self._mass,
                         self._com, *self._work, out)
        return out

    def frame_points(self, plant, frames, points=None) -> FramePoints:
        """A :class:`FramePoints` for the origins of ``frames`` (frames of ``plant`` fixed
        in bodies of this instance), or for ``points`` (k, 3) [m], one fixed in each frame
        (``p_FQ`` in frame F: the body point ``p_BQ = p_BF + R_BF p_FQ``).

        Raises:
            ConfigError: a frame on a body outside the instance, or ``points`` of another
                shape than (len(frames), 3).
        """
        if points is not None:
            points = np.asarray(points, dtype=float)
            if points.shape != (len(frames), 3) or not np.isfinite(points).all():
                raise ConfigError(f"points has shape {points.shape}, expected finite "
                                  f"({len(frames)}, 3): one point per frame")
        slots, offsets = [], []
        slot_of = {b: i for i, b in enumerate(self.body_indices)}
        for i, frame in enumerate(frames):
            body = frame.body().index()
            if body not in slot_of:
                raise ConfigError(f"frame {frame.name()!r} is on body "
                                  f"{frame.body().name()!r}, outside the model instance")
            slots.append(slot_of[body])
            X_BF = frame.GetFixedPoseInBodyFrame()
            offsets.append(X_BF.translation() if points is None else X_BF.multiply(points[i]))
        return FramePoints(self, np.array(slots, dtype=np.int64), np.array(offsets))


class FramePoints:
    """World position and velocity of points fixed in bodies, from the forward kinematics
    of one :meth:`CenterOfMassKinematics.com_state` call (made by
    :meth:`CenterOfMassKinematics.frame_points`):
    ``p_WQ = p_WB + R_WB p_BQ``, ``v_WQ = v_WBo + ω_WB × (R_WB p_BQ)``."""

    def __init__(self, kinematics: CenterOfMassKinematics, slots, offsets) -> None:
        self._kinematics = kinematics
        self._slots = slots
        self._offsets = offsets

    def __call__(self, state) -> tuple[np.ndarray, np.ndarray]:
        """``(positions, velocities)`` (k, 3) [m, m/s] in the world for ``state = [q; v]``
        (new arrays)."""
        kin = self._kinematics
        kin.com_state(state)
        k = self._slots.shape[0]
        positions, velocities = np.empty((k, 3)), np.empty((k, 3))
        _points_kernel(self._slots, self._offsets, *kin._work, positions, velocities)
        return positions, velocities


@njit(cache=True, nogil=True)
def _points_kernel(slots, p_BQ, R_WB, p_WB, w_WB, v_WB, positions, velocities):
    """``positions[k] = p_WB + R_WB p_BQ`` and ``velocities[k] = v_WBo + ω_WB × R_WB p_BQ``
    of the body ``slots[k]``, from the filled work arrays of :func:`com_state_kernel`."""
    r = np.empty(3)
    for k in range(slots.shape[0]):
        b = slots[k]
        for i in range(3):
            r[i] = R_WB[b, i, 0] * p_BQ[k, 0] + R_WB[b, i, 1] * p_BQ[k, 1] + R_WB[b, i, 2] * p_BQ[k, 2]
            positions[k, i] = p_WB[b, i] + r[i]
        w0, w1, w2 = w_WB[b, 0], w_WB[b, 1], w_WB[b, 2]
        velocities[k, 0] = v_WB[b, 0] + w1 * r[2] - w2 * r[1]
        velocities[k, 1] = v_WB[b, 1] + w2 * r[0] - w0 * r[2]
        velocities[k, 2] = v_WB[b, 2] + w0 * r[1] - w1 * r[0]
