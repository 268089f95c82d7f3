category: spray_bottle
mesh: mesh.obj
mass_kg: 0.1217
functional_point:
- 0.034867
- 0.0
- 0.08869
functional_axis:
- 0.976978
- 0.0
- 0.213342
name: train_10
color_rgba:
- 0.647
- 0.735
- 0.857
- 1.0
split: train
params:
  height_m: 0.140471
  body_radius_m: 0.036585
  depth_ratio: 0.753869
  section_exponent: 3.163046
  taper: 0.032205
  waist: 0.087519
  shoulder_frac: 0.169684
  neck_radius_m: 0.012659
  neck_height_m: 0.035196
  head_height_m: 0.04036
  head_length_m: 0.078169
  head_width_m: 0.032963
  head_back_frac: 0.297363
  nozzle_length_m: 0.00715
  nozzle_radius_m: 0.005267
  trigger_length_m: 0.028426
  trigger_width_m: 0.02029
  trigger_angle_deg: 12.318265
  trigger_gap_m: 0.010965
  guard: true
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
