category: spray_bottle
mesh: mesh.obj
mass_kg: 0.2319
functional_point:
- 0.040971
- 0.0
- 0.226382
functional_axis:
- 0.941646
- 0.0
- 0.336606
name: val_01
color_rgba:
- 0.238
- 0.293
- 0.562
- 1.0
split: validation
params:
  height_m: 0.265265
  body_radius_m: 0.034312
  depth_ratio: 0.765968
  section_exponent: 2.638317
  taper: 0.124307
  waist: 0.119238
  shoulder_frac: 0.085381
  neck_radius_m: 0.014639
  neck_height_m: 0.036534
  head_height_m: 0.026477
  head_length_m: 0.070018
  head_width_m: 0.034061
  head_back_frac: 0.285474
  nozzle_length_m: 0.013196
  nozzle_radius_m: 0.004386
  trigger_length_m: 0.032348
  trigger_width_m: 0.014763
  trigger_angle_deg: 19.670231
  trigger_gap_m: 0.012577
  guard: true
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
