category: spray_bottle
mesh: mesh.obj
mass_kg: 0.2596
functional_point:
- 0.040834
- 0.0
- 0.214583
functional_axis:
- 0.996869
- 0.0
- 0.079069
name: train_03
color_rgba:
- 0.318
- 0.34
- 0.192
- 1.0
split: train
params:
  height_m: 0.257416
  body_radius_m: 0.040012
  depth_ratio: 0.709079
  section_exponent: 3.797955
  taper: -0.118949
  waist: 0.013355
  shoulder_frac: 0.10274
  neck_radius_m: 0.013239
  neck_height_m: 0.043017
  head_height_m: 0.027799
  head_length_m: 0.063436
  head_width_m: 0.033068
  head_back_frac: 0.160897
  nozzle_length_m: 0.007998
  nozzle_radius_m: 0.004941
  trigger_length_m: 0.03347
  trigger_width_m: 0.020814
  trigger_angle_deg: 4.535043
  trigger_gap_m: 0.018152
  guard: true
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
