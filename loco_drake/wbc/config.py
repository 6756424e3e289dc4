"""Parameters of the whole-body QP controller (weights, gains, limits, solver).

No ``from __future__ import annotations``: ``yaml_load_typed`` reads the field types.
"""

import dataclasses
import math
from dataclasses import dataclass

from loco_drake.errors import ConfigError
from loco_drake.tools.aca import AcaConfig
from loco_drake.tools.quaternions import QuaternionTrackingGains
from loco_drake.tools.validation import check_choice, check_nonnegative, check_positive

#: Solver names accepted by :class:`WbcConfig` (see ``loco_drake.wbc.solvers``).
SOLVER_NAMES = ("daqp", "osqp", "clarabel")
#: [kg] mass of the bundled humanoids, the robot :class:`WbcConfig`'s weights and force
#: bound are stated for (with its leg length, ``robots.config.REFERENCE_LEG_LENGTH``).
REFERENCE_MASS = 70.4


@dataclass
class WbcConfig:
    """Whole-body QP parameters (Sec. 4.2-4.3).

    Weights are the diagonal entries of ``W_i`` in (4.30) (units: 1/unit² of the task).
    They are stated for the bundled humanoid (:data:`REFERENCE_MASS`, leg length 0.83 m);
    with ``scale_to_robot`` the controller rescales those in force and torque units to the
    robot it controls (:meth:`scaled_to_robot`), so that every task keeps its share of the
    cost on a lighter or heavier humanoid.
    Gains are given as one double real eigenvalue ``λ < 0`` per PD loop, i.e.
    ``k_p = λ²``, ``k_d = -2λ`` (pole placement (3.7), critically damped).

    Attributes:
        com_force_weight: [1/N²] CoM force rows of the wrench task (4.11).
        com_torque_weight: [1/(N m)²] CoM torque rows of the wrench task (4.11).
        stance_foot_weight: [s⁴/m²] 6-D acceleration rows of a stance foot (4.21).
        swing_foot_weight: [s⁴/m²] same for a swing foot (the thesis uses ~1/100 of stance).
        foot_angular_scale: [m²] the angular rows of a foot task get the weight of its
            linear rows times this factor (a squared lever arm: it weights ``ω̇`` like the
            acceleration ``ω̇ × r`` of a sole corner at ``|r| = sqrt(scale)``).
        torso_weight: [s⁴/rad²] torso angular acceleration rows (4.24).
        posture_weight: [s⁴/rad²] joint acceleration rows of the posture task (4.27).
        swing_leg_posture_scale: [-] factor on ``posture_weight`` for the joints of a leg
            whose foot is swinging (the joints between the pelvis and that foot). A leg of
            six joints has no null space under its 6-D swing-foot task, so its posture rows
            only pull against that task; their damping term ``-k_d q̇`` grows with the
            swing's joint rates (1: the thesis' uniform posture task).
        torque_damping_weight: [1/(N m)²] regularisation of ``τ`` (4.28).
        force_damping_weight: [1/N²] regularisation of ``p`` (4.28).
        angular_momentum_gain: ``k_l`` [1/s] of (4.10), >= 0.
        swing_eigenvalue: [1/s] swing-foot tracking (4.16) and orientation (3.34).
        torso_eigenvalue: [1/s] torso orientation tracking (4.25).
        posture_eigenvalue: [1/s] posture regulation (4.26).
        stance_damping: [1/s] optional stance-foot velocity damping
            (``a_des = -k v``; 0 gives the thesis' ``a_des = 0``).
        friction_margin: [-] factor (0, 1] on the robot's friction coefficient for the
            pyramid edges.
        max_force: [N] upper bound ``p_max`` of each magnitude of a foot in contact.
        joint_limits: Add ACA rows (3.9)-(3.13) keeping joints inside their position and
            velocity limits.
        aca_position_eigenvalue: [1/s] double eigenvalue of the position attractor (3.9).
        aca_velocity_eigenvalue: [1/s] eigenvalue of the velocity attractor (3.10).
        solver: ``"daqp"`` (default), ``"osqp"`` or ``"clarabel"``.
        scale_to_robot: Rescale the weights and ``max_force`` from the bundled humanoid to
            the controlled robot's mass and leg length (:meth:`scaled_to_robot`; exact
            identity for the bundled robots).
    """

    com_force_weight: float = 1.0
    com_torque_weight: float = 4.0
    stance_foot_weight: float = 1e4
    swing_foot_weight: float = 1e2
    foot_angular_scale: float = 0.01
    torso_weight: float = 30.0
    posture_weight: float = 1.0
    swing_leg_posture_scale: float = 1.0
    torque_damping_weight: float = 1e-4
    force_damping_weight: float = 1e-4
    angular_momentum_gain: float = 2.0
    swing_eigenvalue: float = -20.0
    torso_eigenvalue: float = -12.0
    posture_eigenvalue: float = -8.0
    stance_damping: float = 0.0
    friction_margin: float = 0.9
    max_force: float = 2000.0
    joint_limits: bool = True
    aca_position_eigenvalue: float = -20.0
    aca_velocity_eigenvalue: float = -50.0
    solver: str = "daqp"
    scale_to_robot: bool = True

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first invalid field."""
        for name in ("com_force_weight", "com_torque_weight", "stance_foot_weight",
                     "swing_foot_weight", "foot_angular_scale", "torso_weight", "posture_weight",
                     "swing_leg_posture_scale", "angular_momentum_gain", "stance_damping"):
            check_nonnegative(name, getattr(self, name))
        for name in ("torque_damping_weight", "force_damping_weight", "max_force"):
            check_positive(name, getattr(self, name))
        for name in ("swing_eigenvalue", "torso_eigenvalue", "posture_eigenvalue",
                     "aca_position_eigenvalue", "aca_velocity_eigenvalue"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value < 0):
                raise ConfigError(f"{name}={value!r} must be finite and < 0")
        margin = check_positive("friction_margin", self.friction_margin)
        if margin > 1.0:
            raise ConfigError(f"friction_margin={margin!r} must be <= 1")
        check_choice("solver", self.solver, SOLVER_NAMES)

    def scaled_to_robot(self, mass: float, length_scale: float) -> "WbcConfig":
        """The config for a robot of ``mass`` [kg] and leg length ``length_scale`` times the
        bundled humanoid's.

        With ``s_m = mass / REFERENCE_MASS`` and ``s_l = length_scale``, forces scale like
        ``s_m`` (weight) and torques like ``s_m s_l`` (weight times lever arm), so their
        weights scale like ``1/s_m²`` (``com_force_weight``, ``force_damping_weight``) and
        ``1/(s_m s_l)²`` (``com_torque_weight``, ``torque_damping_weight``); the squared
        lever arm ``foot_angular_scale`` scales like ``s_l²`` and the force bound
        ``max_force`` like ``s_m``. Acceleration-level weights (feet, torso, posture) and
        the gains are the same for every robot. Unchanged if ``scale_to_robot`` is False.

        Raises:
            ConfigError: ``mass`` or ``length_scale`` not finite and positive.
        """
        check_positive("mass", mass)
        check_positive("length_scale", length_scale)
        if not self.scale_to_robot:
            return self
        s_m, s_l = float(mass) / REFERENCE_MASS, float(length_scale)
        if abs(s_m - 1.0) < 1e-9 and abs(s_l - 1.0) < 1e-9:
            return self
        return dataclasses.replace(
            self,
            com_force_weight=self.com_force_weight / s_m**2,
            force_damping_weight=self.force_damping_weight / s_m**2,
            com_torque_weight=self.com_torque_weight / (s_m * s_l) ** 2,
            torque_damping_weight=self.torque_damping_weight / (s_m * s_l) ** 2,
            foot_angular_scale=self.foot_angular_scale * s_l**2,
            max_force=self.max_force * s_m)

    @staticmethod
    def pd_gains(eigenvalue: float) -> tuple[float, float]:
        """``(k_p, k_d) = (λ², -2λ)`` of a critically damped loop with double eigenvalue λ."""
        return eigenvalue * eigenvalue, -2.0 * eigenvalue

    @property
    def aca(self) -> AcaConfig:
        """The ACA eigenvalues as :class:`~loco_drake.tools.aca.AcaConfig`."""
        lam = self.aca_position_eigenvalue
        return AcaConfig((lam, lam), self.aca_velocity_eigenvalue)

    def quaternion_gains(self, eigenvalue: float) -> QuaternionTrackingGains:
        """Quaternion tracking gains (3.34) for a double eigenvalue ``λ``."""
        kp, kd = self.pd_gains(eigenvalue)
        return QuaternionTrackingGains(kp=kp, kd=kd)
