category: watering_can
mesh: mesh.obj
mass_kg: 0.4
functional_point:
- -0.102493
- 0.0
- 0.158761
functional_axis:
- 0.0
- 0.0
- 1.0
name: val_02
color_rgba:
- 0.813
- 0.375
- 0.507
- 1.0
split: validation
params:
  height_m: 0.288657
  body_radius_m: 0.055282
  depth_ratio: 0.918741
  taper: -0.107586
  top_round_frac: 0.075544
  spout_height_frac: 0.236087
  spout_angle_deg: 54.735034
  spout_length_m: 0.183084
  spout_radius_m: 0.009257
  rose_radius_m: 0.025464
  handle_radius_m: 0.008371
  handle_reach_m: 0.055894
  handle_span_frac: 0.413221
  arch_height_m: 0.06585
  rose: true
  arch_handle: false
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
