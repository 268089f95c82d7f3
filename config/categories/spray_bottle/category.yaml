# spray_bottle: written by `python -m sim.objects.category_files` (see ARTIFACTS.md).
# canonical = instances/train/train_07 (nearest the mean training parameters)
category: spray_bottle
canonical: canonical
functional_grasp:
  frame: right_palm_center
  xyz: [-0.036727, -0.04, 0.153452]
  quat_xyzw: [0.5, 0.5, 0.5, 0.5]
  pregrasp_offset_m: [-0.06, 0.0, -0.03]
  joints: [right_thumb_joint0, right_thumb_joint1, right_thumb_joint2, right_index_joint1, right_index_joint2, right_middle_joint1,
    right_middle_joint2, right_ring_joint1, right_ring_joint2, right_little_joint1, right_little_joint2]
  open: [0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  closed: [0.0, 0.0, 0.0, 0.3, 1.6, 1.3, 1.5, 1.3, 1.5, 1.3, 1.5]
  max_effort_nm: [3.0, 3.0, 2.0, 3.0, 2.0, 3.0, 2.0, 3.0, 2.0, 3.0, 2.0]
supportive_gripper: {width_min_m: 0.015, width_max_m: 0.1}
perception:
  extent_min_m: [0.1194, 0.0599, 0.0485]
  extent_max_m: [0.3349, 0.1336, 0.0996]
