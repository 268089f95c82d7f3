category: watering_can
mesh: mesh.obj
mass_kg: 0.2873
functional_point:
- -0.104083
- 0.0
- 0.159173
functional_axis:
- 0.0
- 0.0
- 1.0
name: train_02
color_rgba:
- 0.528
- 0.92
- 0.456
- 1.0
split: train
params:
  height_m: 0.289405
  body_radius_m: 0.049327
  depth_ratio: 0.705702
  taper: 0.030726
  top_round_frac: 0.198983
  spout_height_frac: 0.304544
  spout_angle_deg: 52.451735
  spout_length_m: 0.185561
  spout_radius_m: 0.013834
  rose_radius_m: 0.027834
  handle_radius_m: 0.008012
  handle_reach_m: 0.067752
  handle_span_frac: 0.326403
  arch_height_m: 0.052597
  rose: false
  arch_handle: false
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
