category: watering_can
mesh: mesh.obj
mass_kg: 0.2011
functional_point:
- -0.097372
- 0.0
- 0.075577
functional_axis:
- 0.0
- 0.0
- 1.0
name: light_green
color_rgba:
- 0.5
- 0.85
- 0.35
- 1.0
split: test
params:
  height_m: 0.137413
  body_radius_m: 0.045857
  depth_ratio: 0.927944
  taper: -0.255804
  top_round_frac: 0.115117
  spout_height_frac: 0.291523
  spout_angle_deg: 57.830834
  spout_length_m: 0.10177
  spout_radius_m: 0.012965
  rose_radius_m: 0.017355
  handle_radius_m: 0.009105
  handle_reach_m: 0.059014
  handle_span_frac: 0.419217
  arch_height_m: 0.064665
  rose: false
  arch_handle: false
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
