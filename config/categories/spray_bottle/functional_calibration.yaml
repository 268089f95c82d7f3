# functional point calibration of the scaled rigid registration (skills/register/calibration.py)
made_by: python -m executive.tools.functional_calibration --category spray_bottle --seed
  0
model: linear, ridge 0.01
views:
  train_views: 48
  used: 47
  instances: 16
  left_out:
  - train_10 yaw -45
leave_one_instance_out:
  none:
    loo_median_mm: 6.9
    loo_mean_mm: 8.7
  offset:
    loo_median_mm: 7.1
    loo_mean_mm: 7.9
  linear ridge 0.01:
    loo_median_mm: 5.8
    loo_mean_mm: 6.4
  linear ridge 0.1:
    loo_median_mm: 6.4
    loo_mean_mm: 6.5
offset_m:
- -0.003121
- -0.001226
- -0.003351
gain_m:
- - -0.042429
  - -0.001623
  - 0.007807
- - 0.001778
  - 0.008866
  - 0.002483
- - -0.020795
  - 0.017152
  - 0.009569
provenance:
  command: python -m executive.tools.functional_calibration --category spray_bottle --seed
    0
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
  - train/train_08
  - train/train_09
  - train/train_10
  - train/train_11
  - train/train_12
  - train/train_13
  - train/train_14
  - train/train_15
