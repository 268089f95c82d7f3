category: watering_can
mesh: mesh.obj
mass_kg: 0.3592
functional_point:
- -0.109343
- 0.0
- 0.115884
functional_axis:
- 0.0
- 0.0
- 1.0
name: val_04
color_rgba:
- 0.608
- 0.166
- 0.313
- 1.0
split: validation
params:
  height_m: 0.210698
  body_radius_m: 0.058149
  depth_ratio: 0.965221
  taper: -0.16727
  top_round_frac: 0.16036
  spout_height_frac: 0.118708
  spout_angle_deg: 45.786141
  spout_length_m: 0.16327
  spout_radius_m: 0.011811
  rose_radius_m: 0.016375
  handle_radius_m: 0.010705
  handle_reach_m: 0.057868
  handle_span_frac: 0.395714
  arch_height_m: 0.051615
  rose: true
  arch_handle: false
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
