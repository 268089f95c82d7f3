category: spray_bottle
mesh: mesh.obj
mass_kg: 0.2821
functional_point:
- 0.046248
- 0.0
- 0.23092
functional_axis:
- 0.95571
- 0.0
- 0.294309
name: train_12
color_rgba:
- 0.738
- 0.81
- 0.352
- 1.0
split: train
params:
  height_m: 0.285195
  body_radius_m: 0.035085
  depth_ratio: 0.881346
  section_exponent: 2.873737
  taper: 0.129996
  waist: 0.110713
  shoulder_frac: 0.13679
  neck_radius_m: 0.015768
  neck_height_m: 0.029165
  head_height_m: 0.038784
  head_length_m: 0.073307
  head_width_m: 0.026719
  head_back_frac: 0.22117
  nozzle_length_m: 0.011177
  nozzle_radius_m: 0.004452
  trigger_length_m: 0.037417
  trigger_width_m: 0.018655
  trigger_angle_deg: 17.116131
  trigger_gap_m: 0.0166
  guard: true
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
