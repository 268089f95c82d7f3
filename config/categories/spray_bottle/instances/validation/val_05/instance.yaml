category: spray_bottle
mesh: mesh.obj
mass_kg: 0.1137
functional_point:
- 0.048122
- 0.0
- 0.105685
functional_axis:
- 0.953007
- 0.0
- 0.302949
name: val_05
color_rgba:
- 0.796
- 0.509
- 0.495
- 1.0
split: validation
params:
  height_m: 0.152497
  body_radius_m: 0.031401
  depth_ratio: 0.718356
  section_exponent: 2.708801
  taper: -0.11696
  waist: 0.116536
  shoulder_frac: 0.134079
  neck_radius_m: 0.015418
  neck_height_m: 0.04227
  head_height_m: 0.029777
  head_length_m: 0.064444
  head_width_m: 0.029683
  head_back_frac: 0.185303
  nozzle_length_m: 0.011396
  nozzle_radius_m: 0.006718
  trigger_length_m: 0.040535
  trigger_width_m: 0.0166
  trigger_angle_deg: 17.634803
  trigger_gap_m: 0.018138
  guard: false
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
