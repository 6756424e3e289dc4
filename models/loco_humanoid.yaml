# Robot config of the bundled humanoid.
# Load with loco_drake.robots.load_robot_config('loco_humanoid').
#
# Sign conventions (world x forward, y left, z up; zero configuration = standing
# straight with flat feet): pitch joints turn about +y, so a positive hip pitch
# swings the leg BACKWARD (hip flexion is negative), a positive knee angle bends
# the knee naturally (limits [0, 2.4] rad), a negative ankle pitch lifts the toes;
# positive waist pitch leans the torso forward. Roll joints turn about +x: a
# positive roll moves the limb to the left (+y), i.e. abduction is positive on the
# left and negative on the right. Yaw joints turn about +z. The elbow turns
# about -y, so a positive elbow angle flexes it.
name: loco_humanoid
model_file: loco_humanoid.urdf   # relative to this file
pelvis_body: pelvis        # floating base
torso_body: torso
left_foot_body: left_foot  # frame at the ankle centre, 0.08 m above the sole
right_foot_body: right_foot
left_sole_frame: left_sole # centre of the sole bottom, axes of the foot frame
right_sole_frame: right_sole
# [m] sole corners in the foot frame (front-left, front-right, back-left, back-right):
# where the four collision spheres touch flat ground. The sole is 0.22 x 0.10 m,
# centred 0.05 m ahead of the ankle.
sole_corners:
  - [0.16, 0.05, -0.08]
  - [0.16, -0.05, -0.08]
  - [-0.06, 0.05, -0.08]
  - [-0.06, -0.05, -0.08]
# [rad] nominal posture: bent knees (leg not singular), feet flat; unlisted joints 0.
nominal_posture:
  left_hip_pitch: -0.2
  left_knee: 0.4
  left_ankle_pitch: -0.2
  right_hip_pitch: -0.2
  right_knee: 0.4
  right_ankle_pitch: -0.2
  left_shoulder_roll: 0.15
  right_shoulder_roll: -0.15
  left_elbow: 0.3
  right_elbow: 0.3
# [N m] torque limits per joint (override the URDF efforts).
torque_limits:
  waist_yaw: 150.0
  waist_pitch: 150.0
  left_hip_yaw: 100.0
  left_hip_roll: 150.0
  left_hip_pitch: 200.0
  left_knee: 200.0
  left_ankle_pitch: 100.0
  left_ankle_roll: 80.0
  right_hip_yaw: 100.0
  right_hip_roll: 150.0
  right_hip_pitch: 200.0
  right_knee: 200.0
  right_ankle_pitch: 100.0
  right_ankle_roll: 80.0
  left_shoulder_pitch: 40.0
  left_shoulder_roll: 40.0
  left_shoulder_yaw: 40.0
  left_elbow: 40.0
  right_shoulder_pitch: 40.0
  right_shoulder_roll: 40.0
  right_shoulder_yaw: 40.0
  right_elbow: 40.0
friction: 0.8     # [-] foot-ground Coulomb coefficient
leg_length: 0.83  # [m] hip pitch axis to ankle centre, straight leg (0.42 + 0.41)
# Joint roles: which joint is which, for what needs a particular joint (the running
# metrics' arm swing and leg saturation).
joint_roles:
  left_hip_yaw: left_hip_yaw
  left_hip_roll: left_hip_roll
  left_hip_pitch: left_hip_pitch
  left_knee: left_knee
  left_ankle_pitch: left_ankle_pitch
  left_ankle_roll: left_ankle_roll
  left_shoulder_pitch: left_shoulder_pitch
  left_shoulder_roll: left_shoulder_roll
  left_shoulder_yaw: left_shoulder_yaw
  left_elbow: left_elbow
  right_hip_yaw: right_hip_yaw
  right_hip_roll: right_hip_roll
  right_hip_pitch: right_hip_pitch
  right_knee: right_knee
  right_ankle_pitch: right_ankle_pitch
  right_ankle_roll: right_ankle_roll
  right_shoulder_pitch: right_shoulder_pitch
  right_shoulder_roll: right_shoulder_roll
  right_shoulder_yaw: right_shoulder_yaw
  right_elbow: right_elbow
  waist_yaw: waist_yaw
  waist_pitch: waist_pitch
