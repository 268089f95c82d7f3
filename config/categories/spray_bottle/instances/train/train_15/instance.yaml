category: spray_bottle
mesh: mesh.obj
mass_kg: 0.3025
functional_point:
- 0.045892
- 0.0
- 0.21347
functional_axis:
- 0.952033
- 0.0
- 0.305995
name: train_15
color_rgba:
- 0.458
- 0.426
- 0.647
- 1.0
split: train
params:
  height_m: 0.255758
  body_radius_m: 0.039887
  depth_ratio: 0.821346
  section_exponent: 3.523789
  taper: 0.12336
  waist: 0.084714
  shoulder_frac: 0.138979
  neck_radius_m: 0.014292
  neck_height_m: 0.030085
  head_height_m: 0.028742
  head_length_m: 0.080798
  head_width_m: 0.03585
  head_back_frac: 0.175289
  nozzle_length_m: 0.013423
  nozzle_radius_m: 0.004257
  trigger_length_m: 0.033939
  trigger_width_m: 0.021793
  trigger_angle_deg: 17.818012
  trigger_gap_m: 0.018081
  guard: false
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
