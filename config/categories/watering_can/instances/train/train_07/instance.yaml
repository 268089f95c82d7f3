category: watering_can
mesh: mesh.obj
mass_kg: 0.2448
functional_point:
- -0.103838
- 0.0
- 0.071697
functional_axis:
- 0.0
- 0.0
- 1.0
name: train_07
color_rgba:
- 0.653
- 0.668
- 0.46
- 1.0
split: train
params:
  height_m: 0.130357
  body_radius_m: 0.057767
  depth_ratio: 0.883128
  taper: -0.190863
  top_round_frac: 0.132785
  spout_height_frac: 0.121233
  spout_angle_deg: 50.668207
  spout_length_m: 0.207014
  spout_radius_m: 0.010708
  rose_radius_m: 0.020066
  handle_radius_m: 0.010507
  handle_reach_m: 0.056803
  handle_span_frac: 0.358883
  arch_height_m: 0.065352
  rose: true
  arch_handle: false
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
