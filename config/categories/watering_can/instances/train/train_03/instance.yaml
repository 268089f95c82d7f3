category: watering_can
mesh: mesh.obj
mass_kg: 0.4
functional_point:
- -0.118367
- 0.0
- 0.164398
functional_axis:
- 0.0
- 0.0
- 1.0
name: train_03
color_rgba:
- 0.385
- 0.681
- 0.854
- 1.0
split: train
params:
  height_m: 0.298906
  body_radius_m: 0.06234
  depth_ratio: 0.938454
  taper: -0.0877
  top_round_frac: 0.152227
  spout_height_frac: 0.373215
  spout_angle_deg: 29.952699
  spout_length_m: 0.163564
  spout_radius_m: 0.009129
  rose_radius_m: 0.018106
  handle_radius_m: 0.010256
  handle_reach_m: 0.063565
  handle_span_frac: 0.406001
  arch_height_m: 0.0642
  rose: true
  arch_handle: false
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
