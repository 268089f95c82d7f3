category: spray_bottle
mesh: mesh.obj
mass_kg: 0.2132
functional_point:
- 0.043216
- 0.0
- 0.171093
functional_axis:
- 0.990674
- 0.0
- 0.136252
name: train_08
color_rgba:
- 0.702
- 0.265
- 0.489
- 1.0
split: train
params:
  height_m: 0.226736
  body_radius_m: 0.033721
  depth_ratio: 0.971192
  section_exponent: 2.941499
  taper: 0.110646
  waist: 0.074853
  shoulder_frac: 0.149437
  neck_radius_m: 0.013172
  neck_height_m: 0.039321
  head_height_m: 0.040209
  head_length_m: 0.094291
  head_width_m: 0.029947
  head_back_frac: 0.219261
  nozzle_length_m: 0.008011
  nozzle_radius_m: 0.004104
  trigger_length_m: 0.034833
  trigger_width_m: 0.01724
  trigger_angle_deg: 7.831007
  trigger_gap_m: 0.019471
  guard: false
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
