category: spray_bottle
mesh: mesh.obj
mass_kg: 0.104
functional_point:
- 0.040114
- 0.0
- 0.094574
functional_axis:
- 0.960826
- 0.0
- 0.277153
name: blue
color_rgba:
- 0.15
- 0.35
- 0.85
- 1.0
split: test
params:
  height_m: 0.145058
  body_radius_m: 0.027842
  depth_ratio: 0.874547
  section_exponent: 2.32601
  taper: -0.139296
  waist: 0.022241
  shoulder_frac: 0.083965
  neck_radius_m: 0.013903
  neck_height_m: 0.044719
  head_height_m: 0.031533
  head_length_m: 0.062165
  head_width_m: 0.029214
  head_back_frac: 0.155223
  nozzle_length_m: 0.014865
  nozzle_radius_m: 0.006328
  trigger_length_m: 0.043638
  trigger_width_m: 0.013293
  trigger_angle_deg: 16.090382
  trigger_gap_m: 0.011716
  guard: true
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
