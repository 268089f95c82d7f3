category: watering_can
mesh: mesh.obj
mass_kg: 0.2488
functional_point:
- -0.113542
- 0.0
- 0.090618
functional_axis:
- 0.0
- 0.0
- 1.0
name: yellow
color_rgba:
- 0.98
- 0.85
- 0.1
- 1.0
split: test
params:
  height_m: 0.16476
  body_radius_m: 0.049156
  depth_ratio: 0.991153
  taper: -0.088719
  top_round_frac: 0.164155
  spout_height_frac: 0.151586
  spout_angle_deg: 32.11973
  spout_length_m: 0.215563
  spout_radius_m: 0.013777
  rose_radius_m: 0.025717
  handle_radius_m: 0.008957
  handle_reach_m: 0.06751
  handle_span_frac: 0.34034
  arch_height_m: 0.068721
  rose: true
  arch_handle: false
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
