# Robot config of Unitree's G1 (about 33 kg, 29 joints), from the model shipped by the
# Python package example-robot-data: pip install -e ".[robots]"; then --robot g1.
# The model is taken in as it is (see loco_drake.robots.ingest): contact through spheres at
# the sole corners, every joint actuated with the model's effort limits.
name: g1
model_file: package://example-robot-data/robots/g1_description/urdf/g1_29dof_rev_1_0.urdf
package_paths: ["python:example-robot-data"]
pelvis_body: pelvis
torso_body: torso_link
left_foot_body: left_ankle_roll_link
right_foot_body: right_ankle_roll_link
left_sole_frame: loco_left_sole
right_sole_frame: loco_right_sole
add_sole_frames: true
sole_corners:
  - [0.12, 0.03, -0.035]
  - [0.12, -0.03, -0.035]
  - [-0.05, 0.025, -0.035]
  - [-0.05, -0.025, -0.035]
contact: sole_spheres
sole_sphere_radius: 0.005
actuation: all_joints
friction: 0.8
leg_length: 0.639
# [rad] knees bent well (0.6 rad): the legs keep their reach when stepping.
nominal_posture:
  left_hip_pitch_joint: -0.3
  left_knee_joint: 0.6
  left_ankle_pitch_joint: -0.3
  right_hip_pitch_joint: -0.3
  right_knee_joint: 0.6
  right_ankle_pitch_joint: -0.3
  left_shoulder_roll_joint: 0.15
  right_shoulder_roll_joint: -0.15
  left_elbow_joint: 0.9
  right_elbow_joint: 0.9
joint_roles:
  left_hip_yaw: left_hip_yaw_joint
  left_hip_roll: left_hip_roll_joint
  left_hip_pitch: left_hip_pitch_joint
  left_knee: left_knee_joint
  left_ankle_pitch: left_ankle_pitch_joint
  left_ankle_roll: left_ankle_roll_joint
  right_hip_yaw: right_hip_yaw_joint
  right_hip_roll: right_hip_roll_joint
  right_hip_pitch: right_hip_pitch_joint
  right_knee: right_knee_joint
  right_ankle_pitch: right_ankle_pitch_joint
  right_ankle_roll: right_ankle_roll_joint
  left_shoulder_pitch: left_shoulder_pitch_joint
  right_shoulder_pitch: right_shoulder_pitch_joint
  left_shoulder_roll: left_shoulder_roll_joint
  right_shoulder_roll: right_shoulder_roll_joint
  left_shoulder_yaw: left_shoulder_yaw_joint
  right_shoulder_yaw: right_shoulder_yaw_joint
  left_elbow: left_elbow_joint
  right_elbow: right_elbow_joint
  waist_yaw: waist_yaw_joint
  waist_roll: waist_roll_joint
  waist_pitch: waist_pitch_joint
