"""One whole-body controller tick against PlaCo's ``DynamicsSolver`` on the same robot.

Both controllers get the same URDF (``models/loco_humanoid.urdf``, primitives only, which
PlaCo/pinocchio load as is) and the same recorded states: the standing run with a 100 N
torso push of ``benchmarks.qp_recording`` (both feet in contact, 0.45–0.75 s).  The PlaCo
problem is set up with the tasks that correspond to ours:

- CoM task (soft): target = measured CoM and CoM velocity, feed-forward acceleration
  ``F_des/m + g``, i.e. the CoM acceleration our CoM force task (4.11) asks for;
- each sole: a hard frame task on the ``*_sole`` frame at its measured pose, with a planar
  (unilateral 6-D) contact of the sole size 0.22 × 0.10 m and friction ``0.9 μ``, as our
  friction pyramids at the 4 sole corners;
- torso orientation task (soft, upright), posture joints task (soft, nominal posture);
- joint position, velocity and torque limits (ours: ACA rows and the torque box), with the
  robot config's torque limits.

One tick is, for us, ``WholeBodyControl.compute`` (model evaluation, assembly, DAQP solve,
torque extraction); for PlaCo, writing the state (``q``, ``qd``), setting the task targets,
``update_kinematics()`` and ``solve(False)`` (no integration).  The two take turns
(``runner.time_interleaved``), each stepping through the same states.  The state is mapped
between Drake (``[ζ_wxyz, p, joints]``, ``v = [ω_W, v_W, ...]``) and pinocchio
(``[p, ζ_xyzw, joints]``, ``v = [v_B, ω_B, ...]`` in the base frame) by joint name; the CoM
of the two models is compared as a check of the mapping.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from benchmarks.qp_recording import record
from benchmarks.runner import time_interleaved, timing_row
from loco_drake.robots.config import load_robot_config
from loco_drake.wbc.config import WbcConfig
from loco_drake.wbc.controller import WholeBodyControl
from loco_drake.wbc.inputs import ControllerInputs

URDF = Path(__file__).resolve().parents[1] / "models" / "loco_humanoid.urdf"
SOLE_SIZE = (0.22, 0.10)  # [m] length, width (robot config sole corners)
#: Target of the tick comparison: our tick at most as long as PlaCo's (ratio = PlaCo / ours).
TARGET_RATIO = 1.0


def _quat_to_matrix(w, x, y, z) -> np.ndarray:
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


class PlacoTick:
    """PlaCo's dynamics solver set up like our controller (see the module docstring)."""

    def __init__(self, wbc: WholeBodyControl, config: WbcConfig) -> None:
        import placo

        m = wbc.model
        robot_cfg = wbc.robot
        self.robot = r = placo.RobotWrapper(str(URDF))
        self.solver = s = placo.DynamicsSolver(r)
        s.dt = 1e-3
        self.mass = m.mass
        names = list(m.joint_names)
        self.dq = np.asarray(m.q_index)
        self.dv = np.asarray(m.v_index)
        self.pq = np.array([r.get_joint_offset(n) for n in names])
        self.pv = np.array([r.get_joint_v_offset(n) for n in names])
        self.com = s.add_com_task(np.zeros(3))
        self.com.configure("com", "soft", 1.0)
        self.feet = []
        for frame in (robot_cfg.left_sole_frame, robot_cfg.right_sole_frame):
            task = s.add_frame_task(frame, np.eye(4))
            task.configure(frame, "hard", 1.0, 1.0)
            contact = s.add_planar_contact(task)
            contact.length, contact.width = SOLE_SIZE
            contact.mu = robot_cfg.friction * config.friction_margin
            self.feet.append((frame, task, contact))
        self.torso = s.add_orientation_task(robot_cfg.torso_body, np.eye(3))
        self.torso.configure("torso", "soft", 1.0)
        self.posture = s.add_joints_task()
        self.posture.set_joints({n: float(m.q_nominal[i]) for n, i in zip(names, self.dq)})
        self.posture.configure("posture", "soft", 1e-3)
        for n, limit in zip(names, m.torque_limits):
            s.set_torque_limit(n, float(limit))
        s.enable_torque_limits(True)
        s.enable_joint_limits(True)
        s.enable_velocity_limits(True)
        self._g = np.array([0.0, 0.0, -m.gravity])
        self.q = r.state.q.copy()
        self.qd = r.state.qd.copy()
        self.result = None

    def set_state(self, q: np.ndarray, v: np.ndarray) -> None:
        """Write a Drake state into the pinocchio state (see the module docstring)."""
        w, x, y, z = q[0:4]
        R = _quat_to_matrix(w, x, y, z)
        pq, pqd = self.q, self.qd
        pq[0:3] = q[4:7]
        pq[3:7] = (x, y, z, w)
        pq[self.pq] = q[self.dq]
        pqd[0:3] = R.T @ v[3:6]
        pqd[3:6] = R.T @ v[0:3]
        pqd[self.pv] = v[self.dv]
        self.robot.state.q = pq
        self.robot.state.qd = pqd

    def tick(self, q, v, com_force) -> np.ndarray:
        """One full tick at Drake state ``(q, v)``; returns the joint torques (our order)."""
        r = self.robot
        self.set_state(q, v)
        r.update_kinematics()
        self.com.target_world = r.com_world()
        self.com.dtarget_world = r.com_jacobian() @ self.qd
        self.com.ddtarget_world = np.asarray(com_force) / self.mass + self._g
        for frame, task, _ in self.feet:
            task.T_world_frame = r.get_T_world_frame(frame)
        self.result = self.solver.solve(False)
        return self.result.tau[6:][self.pv - 6]


def _placo_version() -> str:
    import importlib.metadata

    try:
        return importlib.metadata.version("placo")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def run(quick: bool) -> list[dict]:
    """Tick-time rows (ours vs PlaCo) and sanity rows; one note row if PlaCo is missing."""
    try:
        import placo  # noqa: F401
    except ImportError as exc:
        return [{"case": "standing push", "metric": "controller tick vs PlaCo DynamicsSolver",
                 "unit": "-", "value": 0.0,
                 "note": f"skipped: placo is not importable ({exc}); pip install placo "
                         "(the bench extra)"}]
    rec = record("stand", 0.0, 0.02, 1) if quick else record("stand", 0.45, 0.75, 1)
    config = WbcConfig()
    wbc = WholeBodyControl(load_robot_config("loco_humanoid"), config)
    theirs = PlacoTick(wbc, config)
    states = [ControllerInputs(s.q, s.v, s.contact, s.com_force) for s in rec.inputs]
    n = len(states)
    # Mapping check and solution sanity over the recorded states.
    com_err, tau_diff, fz_err, ok = [], [], [], 0
    for s in states:
        ours = wbc.compute(s)
        tau = theirs.tick(s.q, s.v, s.com_force)
        ok += bool(theirs.result.success)
        com_err.append(np.linalg.norm(theirs.robot.com_world() - wbc.model.com))
        tau_diff.append(np.sqrt(np.mean((tau - ours.torques) ** 2)))
        fz = sum(c.wrench[2] for *_, c in theirs.feet)
        fz_err.append(abs(fz - s.com_force[2]))
    counter = {"ours": 0, "placo": 0}

    def ours_tick():
        k = counter["ours"] = (counter["ours"] + 1) % n
        wbc.compute(states[k])

    def placo_tick():
        k = counter["placo"] = (counter["placo"] + 1) % n
        s = states[k]
        theirs.tick(s.q, s.v, s.com_force)

    t = time_interleaved({"ours": ours_tick, "placo": placo_tick},
                         rounds=4 if quick else 300, warmup=5 if quick else 50)
    case = f"standing push, {n} recorded states"
    rows = [timing_row(case, "controller tick: WholeBodyControl.compute (DAQP) vs "
                       "PlaCo update_kinematics + solve", t["ours"], "PlaCo DynamicsSolver",
                       t["placo"],
                       note=("one full tick each (model/dynamics, assembly, QP solve); "
                             f"PlaCo {_placo_version()}, eiquadprog; ours: compiled model "
                             "terms (tools.rigid_body_dynamics), compiled assembly, DAQP"))]
    rows[0].update(target=f"ratio ≥ {TARGET_RATIO:g}",
                   target_met=bool(rows[0]["ratio"] >= TARGET_RATIO))
    rows += [
        {"case": case, "metric": "CoM difference Drake vs pinocchio model, max (mapping check)",
         "unit": "m", "value": float(max(com_err))},
        {"case": case, "metric": "PlaCo solves reported successful", "unit": "count",
         "value": float(ok), "note": f"of {n}"},
        {"case": case, "metric": "PlaCo total contact normal force − F_des,z, max",
         "unit": "N", "value": float(max(fz_err))},
        {"case": case, "metric": "PlaCo total contact normal force − F_des,z, median",
         "unit": "N", "value": float(np.median(fz_err)),
         "note": "PlaCo's CoM task is soft against hard sole tasks: its contact force "
                 "follows F_des only as far as the feet's tasks allow"},
        {"case": case, "metric": "RMS joint-torque difference ours vs PlaCo, median",
         "unit": "N m", "value": float(np.median(tau_diff)),
         "note": "different task weights and contact models (pyramids at corners vs planar "
                 "wrench): the solutions are alike, not equal"},
    ]
    return rows


if __name__ == "__main__":
    for row in run(quick=False):
        print(row)
