category: spray_bottle
mesh: mesh.obj
mass_kg: 0.1248
functional_point:
- 0.038617
- 0.0
- 0.097133
functional_axis:
- 0.95301
- 0.0
- 0.302938
name: train_02
color_rgba:
- 0.704
- 0.643
- 0.287
- 1.0
split: train
params:
  height_m: 0.143911
  body_radius_m: 0.035948
  depth_ratio: 0.75575
  section_exponent: 3.608826
  taper: -0.119311
  waist: 0.022796
  shoulder_frac: 0.205597
  neck_radius_m: 0.012812
  neck_height_m: 0.039412
  head_height_m: 0.034079
  head_length_m: 0.087158
  head_width_m: 0.031259
  head_back_frac: 0.196126
  nozzle_length_m: 0.00968
  nozzle_radius_m: 0.004021
  trigger_length_m: 0.032262
  trigger_width_m: 0.021274
  trigger_angle_deg: 17.63418
  trigger_gap_m: 0.012618
  guard: true
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
