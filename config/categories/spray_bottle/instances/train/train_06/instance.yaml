category: spray_bottle
mesh: mesh.obj
mass_kg: 0.2773
functional_point:
- 0.041444
- 0.0
- 0.246722
functional_axis:
- 0.978184
- 0.0
- 0.207742
name: train_06
color_rgba:
- 0.913
- 0.806
- 0.175
- 1.0
split: train
params:
  height_m: 0.291218
  body_radius_m: 0.0331
  depth_ratio: 0.902016
  section_exponent: 3.500881
  taper: -0.064734
  waist: 0.048393
  shoulder_frac: 0.136616
  neck_radius_m: 0.016184
  neck_height_m: 0.029537
  head_height_m: 0.028427
  head_length_m: 0.088696
  head_width_m: 0.026087
  head_back_frac: 0.239357
  nozzle_length_m: 0.012349
  nozzle_radius_m: 0.005945
  trigger_length_m: 0.036988
  trigger_width_m: 0.016904
  trigger_angle_deg: 11.990033
  trigger_gap_m: 0.013121
  guard: false
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
