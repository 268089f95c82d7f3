category: watering_can
mesh: mesh.obj
mass_kg: 0.2521
functional_point:
- -0.107013
- 0.0
- 0.089744
functional_axis:
- 0.0
- 0.0
- 1.0
name: train_04
color_rgba:
- 0.194
- 0.895
- 0.321
- 1.0
split: canonical
params:
  height_m: 0.163172
  body_radius_m: 0.057876
  depth_ratio: 0.737987
  taper: 0.03438
  top_round_frac: 0.138107
  spout_height_frac: 0.200746
  spout_angle_deg: 49.853359
  spout_length_m: 0.13151
  spout_radius_m: 0.011372
  rose_radius_m: 0.022821
  handle_radius_m: 0.009797
  handle_reach_m: 0.0624
  handle_span_frac: 0.39363
  arch_height_m: 0.063983
  rose: true
  arch_handle: false
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
provenance:
  command: python -m sim.objects.generate
  seed: 2020
  instances:
  - train/train_02
  - train/train_03
  - train/train_04
  - train/train_05
  - train/train_06
  - train/train_07
