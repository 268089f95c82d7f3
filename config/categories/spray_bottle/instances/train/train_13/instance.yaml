category: spray_bottle
mesh: mesh.obj
mass_kg: 0.3186
functional_point:
- 0.039115
- 0.0
- 0.214768
functional_axis:
- 0.995586
- 0.0
- 0.093851
name: train_13
color_rgba:
- 0.36
- 0.513
- 0.66
- 1.0
split: train
params:
  height_m: 0.275173
  body_radius_m: 0.038771
  depth_ratio: 0.898603
  section_exponent: 3.86448
  taper: 0.133034
  waist: 0.041128
  shoulder_frac: 0.123338
  neck_radius_m: 0.012417
  neck_height_m: 0.030174
  head_height_m: 0.041905
  head_length_m: 0.069109
  head_width_m: 0.029319
  head_back_frac: 0.241469
  nozzle_length_m: 0.012371
  nozzle_radius_m: 0.005645
  trigger_length_m: 0.039951
  trigger_width_m: 0.019064
  trigger_angle_deg: 5.385204
  trigger_gap_m: 0.016654
  guard: false
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
