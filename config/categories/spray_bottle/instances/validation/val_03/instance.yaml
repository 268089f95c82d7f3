category: spray_bottle
mesh: mesh.obj
mass_kg: 0.1416
functional_point:
- 0.040723
- 0.0
- 0.134961
functional_axis:
- 0.946551
- 0.0
- 0.322553
name: val_03
color_rgba:
- 0.915
- 0.164
- 0.585
- 1.0
split: validation
params:
  height_m: 0.195494
  body_radius_m: 0.028641
  depth_ratio: 0.90763
  section_exponent: 3.898665
  taper: 0.083287
  waist: 0.07476
  shoulder_frac: 0.192383
  neck_radius_m: 0.014832
  neck_height_m: 0.037496
  head_height_m: 0.04166
  head_length_m: 0.075918
  head_width_m: 0.027072
  head_back_frac: 0.197611
  nozzle_length_m: 0.00998
  nozzle_radius_m: 0.006756
  trigger_length_m: 0.044493
  trigger_width_m: 0.015015
  trigger_angle_deg: 18.817402
  trigger_gap_m: 0.010212
  guard: true
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
