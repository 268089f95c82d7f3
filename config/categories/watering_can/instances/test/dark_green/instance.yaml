category: watering_can
mesh: mesh.obj
mass_kg: 0.1748
functional_point:
- -0.087925
- 0.0
- 0.069045
functional_axis:
- 0.0
- 0.0
- 1.0
name: dark_green
color_rgba:
- 0.08
- 0.35
- 0.15
- 1.0
split: test
params:
  height_m: 0.125537
  body_radius_m: 0.046891
  depth_ratio: 0.719115
  taper: -0.03082
  top_round_frac: 0.143309
  spout_height_frac: 0.369876
  spout_angle_deg: 38.582038
  spout_length_m: 0.162043
  spout_radius_m: 0.013978
  rose_radius_m: 0.025456
  handle_radius_m: 0.009505
  handle_reach_m: 0.051901
  handle_span_frac: 0.348999
  arch_height_m: 0.045376
  rose: true
  arch_handle: false
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
