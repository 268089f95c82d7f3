category: watering_can
mesh: mesh.obj
mass_kg: 0.2487
functional_point:
- -0.089237
- 0.0
- 0.120939
functional_axis:
- 0.0
- 0.0
- 1.0
name: val_00
color_rgba:
- 0.19
- 0.811
- 0.822
- 1.0
split: validation
params:
  height_m: 0.219889
  body_radius_m: 0.047309
  depth_ratio: 0.8016
  taper: -0.237335
  top_round_frac: 0.142941
  spout_height_frac: 0.120524
  spout_angle_deg: 41.923766
  spout_length_m: 0.215862
  spout_radius_m: 0.009854
  rose_radius_m: 0.027596
  handle_radius_m: 0.009522
  handle_reach_m: 0.053337
  handle_span_frac: 0.320463
  arch_height_m: 0.066777
  rose: true
  arch_handle: false
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
