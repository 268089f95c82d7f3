category: watering_can
mesh: mesh.obj
mass_kg: 0.2767
functional_point:
- -0.095832
- 0.0
- 0.086615
functional_axis:
- 0.0
- 0.0
- 1.0
name: train_05
color_rgba:
- 0.213
- 0.756
- 0.314
- 1.0
split: train
params:
  height_m: 0.157482
  body_radius_m: 0.063644
  depth_ratio: 0.73467
  taper: -0.036389
  top_round_frac: 0.170908
  spout_height_frac: 0.28226
  spout_angle_deg: 34.985487
  spout_length_m: 0.145257
  spout_radius_m: 0.01033
  rose_radius_m: 0.027044
  handle_radius_m: 0.009109
  handle_reach_m: 0.050066
  handle_span_frac: 0.38359
  arch_height_m: 0.065795
  rose: false
  arch_handle: false
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
