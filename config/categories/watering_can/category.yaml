# watering_can: written by `python -m sim.objects.category_files` (see ARTIFACTS.md).
# canonical = instances/train/train_04 (nearest the mean training parameters)
category: watering_can
canonical: canonical
functional_grasp:
  frame: right_palm_center
  xyz: [-0.121223, -0.011547, 0.110427]
  quat_xyzw: [-0.67011, 0.053445, -0.058859, 0.737992]
  pregrasp_offset_m: [-0.06, 0.0, -0.04]
  joints: [right_thumb_joint0, right_thumb_joint1, right_thumb_joint2, right_index_joint1, right_index_joint2, right_middle_joint1,
    right_middle_joint2, right_ring_joint1, right_ring_joint2, right_little_joint1, right_little_joint2]
  open: [0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  closed: [0.865, 0.137, 0.0, 1.58, 1.446, 1.58, 1.44, 1.461, 0.939, 1.58, 1.254]
  max_effort_nm: [6.0, 6.0, 4.0, 6.0, 4.0, 6.0, 4.0, 6.0, 4.0, 6.0, 4.0]
supportive_gripper: {width_min_m: 0.015, width_max_m: 0.14}
perception:
  extent_min_m: [0.1533, 0.127, 0.0774]
  extent_max_m: [0.396, 0.3552, 0.1462]
