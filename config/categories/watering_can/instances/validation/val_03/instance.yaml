category: watering_can
mesh: mesh.obj
mass_kg: 0.2033
functional_point:
- -0.100426
- 0.0
- 0.072446
functional_axis:
- 0.0
- 0.0
- 1.0
name: val_03
color_rgba:
- 0.248
- 0.405
- 0.909
- 1.0
split: validation
params:
  height_m: 0.13172
  body_radius_m: 0.04935
  depth_ratio: 0.854413
  taper: -0.254618
  top_round_frac: 0.16934
  spout_height_frac: 0.391879
  spout_angle_deg: 34.590074
  spout_length_m: 0.152632
  spout_radius_m: 0.009984
  rose_radius_m: 0.017172
  handle_radius_m: 0.009403
  handle_reach_m: 0.062015
  handle_span_frac: 0.418075
  arch_height_m: 0.046144
  rose: true
  arch_handle: false
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
