category: spray_bottle
mesh: mesh.obj
mass_kg: 0.1567
functional_point:
- 0.039328
- 0.0
- 0.163429
functional_axis:
- 0.994944
- 0.0
- 0.100435
name: val_02
color_rgba:
- 0.357
- 0.284
- 0.745
- 1.0
split: validation
params:
  height_m: 0.219439
  body_radius_m: 0.030291
  depth_ratio: 0.767224
  section_exponent: 2.099081
  taper: -0.09355
  waist: 0.101055
  shoulder_frac: 0.117001
  neck_radius_m: 0.01441
  neck_height_m: 0.037496
  head_height_m: 0.036259
  head_length_m: 0.08897
  head_width_m: 0.029371
  head_back_frac: 0.167311
  nozzle_length_m: 0.013317
  nozzle_radius_m: 0.006787
  trigger_length_m: 0.04231
  trigger_width_m: 0.020312
  trigger_angle_deg: 5.764237
  trigger_gap_m: 0.014601
  guard: false
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
