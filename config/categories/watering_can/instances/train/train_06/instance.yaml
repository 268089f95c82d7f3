category: watering_can
mesh: mesh.obj
mass_kg: 0.2301
functional_point:
- -0.106918
- 0.0
- 0.089553
functional_axis:
- 0.0
- 0.0
- 1.0
name: train_06
color_rgba:
- 0.283
- 0.412
- 0.939
- 1.0
split: train
params:
  height_m: 0.162824
  body_radius_m: 0.047294
  depth_ratio: 0.947473
  taper: 0.042164
  top_round_frac: 0.084093
  spout_height_frac: 0.214755
  spout_angle_deg: 59.346344
  spout_length_m: 0.179498
  spout_radius_m: 0.012424
  rose_radius_m: 0.019641
  handle_radius_m: 0.010527
  handle_reach_m: 0.059713
  handle_span_frac: 0.349313
  arch_height_m: 0.057281
  rose: true
  arch_handle: false
source: python -m sim.objects.generate (sim.objects.watering_can, splits seeds fixed)
