category: spray_bottle
mesh: mesh.obj
mass_kg: 0.1147
functional_point:
- 0.038524
- 0.0
- 0.090248
functional_axis:
- 0.958312
- 0.0
- 0.285725
name: train_09
color_rgba:
- 0.172
- 0.184
- 0.573
- 1.0
split: train
params:
  height_m: 0.142036
  body_radius_m: 0.033802
  depth_ratio: 0.784902
  section_exponent: 3.604495
  taper: -0.023396
  waist: 0.034767
  shoulder_frac: 0.141442
  neck_radius_m: 0.012998
  neck_height_m: 0.03912
  head_height_m: 0.03817
  head_length_m: 0.070733
  head_width_m: 0.028068
  head_back_frac: 0.24598
  nozzle_length_m: 0.011595
  nozzle_radius_m: 0.005394
  trigger_length_m: 0.033696
  trigger_width_m: 0.018106
  trigger_angle_deg: 16.602197
  trigger_gap_m: 0.012397
  guard: false
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
