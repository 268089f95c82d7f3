# functional point calibration of the scaled rigid registration (skills/register/calibration.py)
made_by: python -m executive.tools.functional_calibration --category watering_can --seed
  0 --functional-weight 20
model: offset
views:
  train_views: 24
  used: 15
  instances: 6
  left_out:
  - train_00 yaw -30
  - train_00 yaw 0
  - train_00 yaw 30
  - train_01 yaw -30
  - train_01 yaw 0
  - train_01 yaw 30
  - train_03 yaw 30
  - train_04 yaw -30
  - train_05 yaw 30
leave_one_instance_out:
  none:
    loo_median_mm: 4.0
    loo_mean_mm: 6.2
  offset:
    loo_median_mm: 3.9
    loo_mean_mm: 6.5
  linear ridge 0.01:
    loo_median_mm: 4.0
    loo_mean_mm: 9.8
  linear ridge 0.1:
    loo_median_mm: 4.4
    loo_mean_mm: 7.6
functional_weight: 20.0
offset_m:
- -0.000825
- -0.000838
- -4.2e-05
gain_m:
- - 0.0
  - 0.0
  - 0.0
- - 0.0
  - 0.0
  - 0.0
- - 0.0
  - 0.0
  - 0.0
provenance:
  command: python -m executive.tools.functional_calibration --category watering_can --seed
    0 --functional-weight 20
  seed: 0
  instances:
  - train/train_00
  - train/train_01
  - train/train_02
  - train/train_03
  - train/train_04
  - train/train_05
  - train/train_06
  - train/train_07
