category: spray_bottle
mesh: mesh.obj
mass_kg: 0.1283
functional_point:
- 0.038706
- 0.0
- 0.172154
functional_axis:
- 0.996557
- 0.0
- 0.082906
name: train_04
color_rgba:
- 0.838
- 0.927
- 0.244
- 1.0
split: train
params:
  height_m: 0.22049
  body_radius_m: 0.026934
  depth_ratio: 0.683851
  section_exponent: 3.159082
  taper: 0.141618
  waist: 0.079258
  shoulder_frac: 0.162795
  neck_radius_m: 0.013895
  neck_height_m: 0.042872
  head_height_m: 0.031486
  head_length_m: 0.062871
  head_width_m: 0.031595
  head_back_frac: 0.347216
  nozzle_length_m: 0.007592
  nozzle_radius_m: 0.006678
  trigger_length_m: 0.036821
  trigger_width_m: 0.01222
  trigger_angle_deg: 4.755598
  trigger_gap_m: 0.016139
  guard: true
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
