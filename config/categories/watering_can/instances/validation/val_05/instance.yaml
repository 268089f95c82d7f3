category: watering_can
mesh: mesh.obj
mass_kg: 0.3893
functional_point:
- -0.093197
- 0.0
- 0.152498
functional_axis:
- 0.0
- 0.0
- 1.0
name: val_05
color_rgba:
- 0.637
- 0.841
- 0.273
- 1.0
split: validation
params:
  height_m: 0.277269
  body_radius_m: 0.059264
  depth_ratio: 0.788093
  taper: -0.198025
  top_round_frac: 0.134534
  spout_height_frac: 0.285624
  spout_angle_deg: 33.132022
  spout_length_m: 0.122668
  spout_radius_m: 0.010637
  rose_radius_m: 0.016205
  handle_radius_m: 0.009403
  handle_reach_m: 0.050499
  handle_span_frac: 0.379387
  arch_height_m: 0.051499
  rose: false
  arch_handle: false
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
