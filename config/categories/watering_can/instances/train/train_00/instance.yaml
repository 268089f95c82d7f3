category: watering_can
mesh: mesh.obj
mass_kg: 0.2461
functional_point:
- -0.012971
- 0.0
- 0.204295
functional_axis:
- 1.0
- 0.0
- 0.0
name: train_00
color_rgba:
- 0.811
- 0.594
- 0.335
- 1.0
split: train
params:
  height_m: 0.204295
  body_radius_m: 0.05683
  depth_ratio: 0.959196
  taper: -0.048215
  top_round_frac: 0.100025
  spout_height_frac: 0.364499
  spout_angle_deg: 43.15327
  spout_length_m: 0.162786
  spout_radius_m: 0.012612
  rose_radius_m: 0.020808
  handle_radius_m: 0.010551
  handle_reach_m: 0.063679
  handle_span_frac: 0.379908
  arch_height_m: 0.068668
  rose: false
  arch_handle: true
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
