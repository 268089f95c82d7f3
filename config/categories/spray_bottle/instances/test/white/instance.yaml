category: spray_bottle
mesh: mesh.obj
mass_kg: 0.182
functional_point:
- 0.040364
- 0.0
- 0.097162
functional_axis:
- 0.945617
- 0.0
- 0.325283
name: white
color_rgba:
- 0.93
- 0.93
- 0.9
- 1.0
split: test
params:
  height_m: 0.147392
  body_radius_m: 0.040044
  depth_ratio: 0.993588
  section_exponent: 3.683486
  taper: -0.093755
  waist: 0.114726
  shoulder_frac: 0.10509
  neck_radius_m: 0.01234
  neck_height_m: 0.031644
  head_height_m: 0.034502
  head_length_m: 0.079924
  head_width_m: 0.033116
  head_back_frac: 0.305347
  nozzle_length_m: 0.005433
  nozzle_radius_m: 0.004651
  trigger_length_m: 0.038513
  trigger_width_m: 0.020284
  trigger_angle_deg: 18.982725
  trigger_gap_m: 0.013352
  guard: false
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
