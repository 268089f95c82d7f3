category: spray_bottle
mesh: mesh.obj
mass_kg: 0.2001
functional_point:
- 0.050427
- 0.0
- 0.141184
functional_axis:
- 0.956047
- 0.0
- 0.293213
name: pink
color_rgba:
- 0.95
- 0.5
- 0.7
- 1.0
split: test
params:
  height_m: 0.199438
  body_radius_m: 0.041256
  depth_ratio: 0.65199
  section_exponent: 2.17144
  taper: -0.107715
  waist: 0.024685
  shoulder_frac: 0.105872
  neck_radius_m: 0.01685
  neck_height_m: 0.026239
  head_height_m: 0.039269
  head_length_m: 0.081289
  head_width_m: 0.033527
  head_back_frac: 0.158489
  nozzle_length_m: 0.011205
  nozzle_radius_m: 0.00518
  trigger_length_m: 0.044041
  trigger_width_m: 0.018948
  trigger_angle_deg: 17.050433
  trigger_gap_m: 0.018651
  guard: false
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
