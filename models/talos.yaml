# Robot config of PAL Robotics' Talos (about 90 kg, 32 actuated joints), from the model shipped by the
# Python package example-robot-data: pip install -e ".[robots]"; then --robot talos.
# The model is taken in as it is (see loco_drake.robots.ingest): contact through spheres at
# the sole corners, every joint actuated with the model's effort limits.
name: talos
model_file: package://example-robot-data/robots/talos_data/robots/talos_reduced_box.urdf
package_paths: ["python:example-robot-data"]
pelvis_body: base_link
torso_body: torso_2_link
left_foot_body: leg_left_6_link
right_foot_body: leg_right_6_link
left_sole_frame: loco_left_sole
right_sole_frame: loco_right_sole
add_sole_frames: true
sole_corners: []
contact: sole_spheres
sole_sphere_radius: 0.005
actuation: all_joints
friction: 0.8
leg_length: 0.705
nominal_posture:
  leg_left_3_joint: -0.411
  leg_left_4_joint: 0.859
  leg_left_5_joint: -0.448
  leg_right_3_joint: -0.411
  leg_right_4_joint: 0.859
  leg_right_5_joint: -0.448
  arm_left_1_joint: 0.25847
  arm_left_2_joint: 0.173046
  arm_left_4_joint: -0.525366
  arm_right_1_joint: -0.25847
  arm_right_2_joint: -0.173046
  arm_right_4_joint: -0.525366
joint_roles:
  left_hip_yaw: leg_left_1_joint
  left_hip_roll: leg_left_2_joint
  left_hip_pitch: leg_left_3_joint
  left_knee: leg_left_4_joint
  left_ankle_pitch: leg_left_5_joint
  left_ankle_roll: leg_left_6_joint
  right_hip_yaw: leg_right_1_joint
  right_hip_roll: leg_right_2_joint
  right_hip_pitch: leg_right_3_joint
  right_knee: leg_right_4_joint
  right_ankle_pitch: leg_right_5_joint
  right_ankle_roll: leg_right_6_joint
  left_shoulder_pitch: arm_left_1_joint
  right_shoulder_pitch: arm_right_1_joint
  left_elbow: arm_left_4_joint
  right_elbow: arm_right_4_joint
  waist_yaw: torso_1_joint
  waist_pitch: torso_2_joint
