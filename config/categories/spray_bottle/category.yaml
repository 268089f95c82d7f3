# spray_bottle: written by `python -m sim.objects.category_files` (see ARTIFACTS.md).
# canonical = instances/train/train_07 (nearest the mean training parameters); the size prior
# from the train instances; provenance: what each part was computed from
category: spray_bottle
canonical: canonical
demo_instance: white
functional_grasp:
  frame: right_palm_center
  xyz: [-0.023795, -0.046627, 0.13436]
  quat_xyzw: [0.476564, 0.439453, 0.516172, 0.559763]
  pregrasp_offset_m: [-0.06, 0.0, -0.03]
  joints: [right_thumb_joint0, right_thumb_joint1, right_thumb_joint2, right_index_joint1, right_index_joint2, right_middle_joint1,
    right_middle_joint2, right_ring_joint1, right_ring_joint2, right_little_joint1, right_little_joint2]
  open: [0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  closed: [1.49, 1.281, 0.415, 0.778, 1.58, 1.192, 1.032, 1.215, 1.168, 1.566, 1.42]
  max_effort_nm: [6.0, 6.0, 4.0, 3.0, 2.0, 6.0, 4.0, 6.0, 4.0, 6.0, 4.0]
  hold_joints: [right_thumb_joint0]
supportive_gripper: {width_min_m: 0.015, width_max_m: 0.1}
success: {frame: right_index_tip, tolerance_m: 0.015}
perception:
  extent_min_m: [0.1194, 0.0599, 0.0485]
  extent_max_m: [0.3349, 0.1336, 0.0974]
provenance:
  command: python -m sim.objects.category_files
  seed: null
  instances: [train/train_00, train/train_01, train/train_02, train/train_03, train/train_04, train/train_05, train/train_06,
    train/train_07, train/train_08, train/train_09, train/train_10, train/train_11, train/train_12, train/train_13, train/train_14,
    train/train_15, validation/val_00, validation/val_01, validation/val_02, validation/val_03, validation/val_04, validation/val_05]
  parts:
    canonical:
      command: python -m sim.objects.generate
      seed: 2019
      instances: [train/train_00, train/train_01, train/train_02, train/train_03, train/train_04, train/train_05, train/train_06,
        train/train_07, train/train_08, train/train_09, train/train_10, train/train_11, train/train_12, train/train_13, train/train_14,
        train/train_15]
    functional_grasp:
      command: python -m sim.objects.functional_search --category spray_bottle --trials 400 --seed 0
      seed: 0
      instances: [train/train_07, train/train_08, train/train_09, train/train_11]
    functional_grasp.palm_offset:
      command: python -m sim.objects.functional_search --category spray_bottle --check-validation --check-perturbations 10
        --seed 0 --offset-x-mm -60.9 -57.9 -54.9 -51.9
      seed: 0
      instances: [validation/val_00, validation/val_01, validation/val_02, validation/val_03, validation/val_04, validation/val_05]
    functional_grasp.hold_joints:
      command: python -m sim.objects.functional_search --category spray_bottle --check-validation --check-perturbations 10
        --seed 0 --offset-x-mm -60.9 -57.9 -54.9 -51.9
      seed: 0
      instances: [validation/val_00, validation/val_01, validation/val_02, validation/val_03, validation/val_04, validation/val_05]
    perception:
      command: python -m sim.objects.category_files
      seed: null
      instances: [train/train_00, train/train_01, train/train_02, train/train_03, train/train_04, train/train_05, train/train_06,
        train/train_07, train/train_08, train/train_09, train/train_10, train/train_11, train/train_12, train/train_13, train/train_14,
        train/train_15]
