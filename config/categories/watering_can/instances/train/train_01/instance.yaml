category: watering_can
mesh: mesh.obj
mass_kg: 0.3489
functional_point:
- -0.012048
- 0.0
- 0.296933
functional_axis:
- 1.0
- 0.0
- 0.0
name: train_01
color_rgba:
- 0.487
- 0.545
- 0.271
- 1.0
split: train
params:
  height_m: 0.296933
  body_radius_m: 0.058446
  depth_ratio: 0.827956
  taper: -0.004132
  top_round_frac: 0.126178
  spout_height_frac: 0.313065
  spout_angle_deg: 29.807344
  spout_length_m: 0.158148
  spout_radius_m: 0.013449
  rose_radius_m: 0.027389
  handle_radius_m: 0.008113
  handle_reach_m: 0.069084
  handle_span_frac: 0.407821
  arch_height_m: 0.055352
  rose: true
  arch_handle: true
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
