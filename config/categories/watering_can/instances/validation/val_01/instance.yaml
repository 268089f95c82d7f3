category: watering_can
mesh: mesh.obj
mass_kg: 0.4
functional_point:
- -0.118865
- 0.0
- 0.129148
functional_axis:
- 0.0
- 0.0
- 1.0
name: val_01
color_rgba:
- 0.883
- 0.657
- 0.229
- 1.0
split: validation
params:
  height_m: 0.234814
  body_radius_m: 0.065204
  depth_ratio: 0.93385
  taper: -0.261683
  top_round_frac: 0.174889
  spout_height_frac: 0.207176
  spout_angle_deg: 30.974557
  spout_length_m: 0.191391
  spout_radius_m: 0.010053
  rose_radius_m: 0.022668
  handle_radius_m: 0.008411
  handle_reach_m: 0.068752
  handle_span_frac: 0.348522
  arch_height_m: 0.067219
  rose: false
  arch_handle: false
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
