category: spray_bottle
mesh: mesh.obj
mass_kg: 0.1964
functional_point:
- 0.04368
- 0.0
- 0.217976
functional_axis:
- 0.984978
- 0.0
- 0.172681
name: train_05
color_rgba:
- 0.241
- 0.546
- 0.298
- 1.0
split: train
params:
  height_m: 0.26262
  body_radius_m: 0.026666
  depth_ratio: 0.986069
  section_exponent: 2.650551
  taper: 0.140139
  waist: 0.052529
  shoulder_frac: 0.168367
  neck_radius_m: 0.016589
  neck_height_m: 0.025295
  head_height_m: 0.030896
  head_length_m: 0.090606
  head_width_m: 0.02917
  head_back_frac: 0.228156
  nozzle_length_m: 0.010379
  nozzle_radius_m: 0.004879
  trigger_length_m: 0.032192
  trigger_width_m: 0.01841
  trigger_angle_deg: 9.943751
  trigger_gap_m: 0.016093
  guard: false
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
