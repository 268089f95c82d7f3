# spray_bottle: written by `python -m sim.objects.category_files` (see ARTIFACTS.md).
# canonical = instances/train/train_07 (nearest the mean training parameters)
category: spray_bottle
canonical: canonical
functional_grasp:
  frame: right_palm_center
  xyz: [-0.023352, -0.008129, 0.149452]
  quat_xyzw: [0.570971, 0.417123, 0.417123, 0.570971]
  pregrasp_offset_m: [-0.06, 0.0, -0.03]
  joints: [right_thumb_joint0, right_thumb_joint1, right_thumb_joint2, right_index_joint1, right_index_joint2, right_middle_joint1,
    right_middle_joint2, right_ring_joint1, right_ring_joint2, right_little_joint1, right_little_joint2]
  open: [0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  closed: [1.204, 1.362, 0.665, 0.683, 1.493, 1.269, 1.205, 1.269, 1.205, 1.269, 1.205]
  max_effort_nm: [6.0, 6.0, 4.0, 3.0, 2.0, 6.0, 4.0, 6.0, 4.0, 6.0, 4.0]
supportive_gripper: {width_min_m: 0.015, width_max_m: 0.1}
perception:
  extent_min_m: [0.1194, 0.0599, 0.0485]
  extent_max_m: [0.3349, 0.1336, 0.0996]
