# watering_can: written by `python -m sim.objects.category_files` (see ARTIFACTS.md).
# canonical = instances/train/train_04 (nearest the mean training parameters); the size prior
# from the train instances; provenance: what each part was computed from
category: watering_can
canonical: canonical
demo_instance: light_green
functional_grasp:
  frame: right_palm_center
  xyz: [-0.119925, -0.009573, 0.099791]
  quat_xyzw: [0.750074, 0.007462, -0.006579, -0.661279]
  pregrasp_offset_m: [-0.06, 0.0, -0.04]
  joints: [right_thumb_joint0, right_thumb_joint1, right_thumb_joint2, right_index_joint1, right_index_joint2, right_middle_joint1,
    right_middle_joint2, right_ring_joint1, right_ring_joint2, right_little_joint1, right_little_joint2]
  open: [0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  closed: [0.937, 0.581, 0.139, 1.6, 1.735, 1.6, 1.836, 1.483, 1.797, 1.6, 1.584]
  max_effort_nm: [6.0, 6.0, 4.0, 6.0, 4.0, 6.0, 4.0, 6.0, 4.0, 6.0, 4.0]
supportive_gripper: {width_min_m: 0.015, width_max_m: 0.14}
success: {frame: right_palm_center, tolerance_m: 0.025}
perception:
  extent_min_m: [0.1781, 0.1441, 0.0835]
  extent_max_m: [0.3575, 0.3552, 0.1462]
provenance:
  command: python -m sim.objects.category_files
  seed: null
  instances: [train/train_00, train/train_01, train/train_02, train/train_03, train/train_04, train/train_05, train/train_06,
    train/train_07]
  parts:
    canonical:
      command: python -m sim.objects.generate
      seed: 2020
      instances: [train/train_02, train/train_03, train/train_04, train/train_05, train/train_06, train/train_07]
    functional_grasp:
      command: python -m sim.objects.functional_search --category watering_can --trials 70 --seed 12 --local --instances train_07
        train_05 train_02
      seed: 12
      instances: [train/train_00, train/train_01, train/train_02, train/train_03, train/train_04, train/train_05, train/train_06,
        train/train_07]
    perception:
      command: python -m sim.objects.category_files
      seed: null
      instances: [train/train_00, train/train_01, train/train_02, train/train_03, train/train_04, train/train_05, train/train_06,
        train/train_07]
