# functional point calibration of the scaled rigid registration (skills/register/calibration.py)
made_by: python -m sim.objects.functional_calibration --category spray_bottle --seed
  0 --functional-weight 20
model: linear, ridge 0.01
views:
  train_views: 48
  used: 48
  instances: 16
  left_out: []
leave_one_instance_out:
  none:
    loo_median_mm: 6.7
    loo_mean_mm: 9.7
  offset:
    loo_median_mm: 7.6
    loo_mean_mm: 9.1
  linear ridge 0.01:
    loo_median_mm: 4.7
    loo_mean_mm: 5.5
  linear ridge 0.1:
    loo_median_mm: 5.2
    loo_mean_mm: 5.5
functional_weight: 20.0
offset_m:
- -0.003099
- -0.002324
- -0.001965
gain_m:
- - -0.044574
  - 0.001048
  - 0.01025
- - 0.004787
  - 0.007427
  - 0.002958
- - -0.000139
  - 0.003942
  - 0.019013
