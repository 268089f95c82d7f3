# The regrasp dual-arm robot. Units: rad, rad/s, rad/s^2, rad/s^3, m.
name: dualarm                      # robot name on the network: keys start with rbt/<name>/
urdf: robot/dualarm.urdf           # relative to config/
groups:
  left_arm: [left_arm_joint1, left_arm_joint2, left_arm_joint3, left_arm_joint4,
             left_arm_joint5, left_arm_joint6, left_arm_joint7]
  right_arm: [right_arm_joint1, right_arm_joint2, right_arm_joint3, right_arm_joint4,
              right_arm_joint5, right_arm_joint6, right_arm_joint7]
  left_hand: [left_finger_a_joint1, left_finger_a_joint2, left_finger_b_joint1,
              left_finger_b_joint2, left_finger_c_joint1, left_finger_c_joint2]
  right_hand: [right_thumb_joint0, right_thumb_joint1, right_thumb_joint2,
               right_index_joint1, right_index_joint2, right_middle_joint1, right_middle_joint2,
               right_ring_joint1, right_ring_joint2, right_little_joint1, right_little_joint2]
# Kinematic limits per group, applied to every joint of the group. Position limits come from
# the URDF (the single source); velocity limits here may only be tighter than the URDF's.
limits:
  left_arm:  {velocity: 1.5, acceleration: 4.0, jerk: 40.0}
  right_arm: {velocity: 1.5, acceleration: 4.0, jerk: 40.0}
  left_hand: {velocity: 2.0, acceleration: 10.0, jerk: 100.0}
  right_hand: {velocity: 2.0, acceleration: 10.0, jerk: 100.0}
frames:
  base: base_link
  left_ee: left_ee                 # supportive gripper tool frame: z approach, x closing
  right_ee: right_palm_center      # functional hand tool frame: z along the fingers, x palm normal
  right_index_tip: right_index_tip
  right_palm_center: right_palm_center
  left_flange: left_flange
  right_flange: right_flange
  camera: head_camera_optical      # optical: z forward, x right, y down
camera:
  name: head
  width: 960
  height: 540
  hfov_deg: 84.1                   # Kinect v2 colour field of view
  vfov_deg: 53.8
  near_m: 0.3
  far_m: 4.5
home:                              # joint positions the robot starts in (rad); filled per joint
  left_arm: [-1.13, 0.75, 1.07, 1.76, 1.16, 1.52, 0.72]     # gripper above the table's left edge, pointing down
  right_arm: [1.13, 0.75, -1.07, 1.76, -1.16, 1.52, -0.72]  # mirror image (joints 1, 3, 5, 7 negated)
  left_hand: [-0.3, 0.0, -0.3, 0.0, -0.3, 0.0]              # open
  right_hand: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
table:                             # the work table in front of the robot (world frame)
  center_xyz: [0.62, 0.0, 0.375]
  size_xyz: [0.6, 1.0, 0.75]       # top surface at z = 0.75 m
hands:                             # named finger configurations (joint order of groups.*_hand) [rad], efforts [N m]
  left:
    open: [-0.3, 0.0, -0.3, 0.0, -0.3, 0.0]
    closed: [1.0, 0.3, 1.0, 0.3, 1.0, 0.3]
    max_effort_nm: [8.0, 3.2, 4.0, 1.6, 4.0, 1.6]   # finger A opposes B and C: their summed effort
  right:
    open: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    max_effort_nm: [3.0, 3.0, 2.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0]
