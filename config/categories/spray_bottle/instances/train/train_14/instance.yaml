category: spray_bottle
mesh: mesh.obj
mass_kg: 0.1955
functional_point:
- 0.044932
- 0.0
- 0.165555
functional_axis:
- 0.9986
- 0.0
- 0.052893
name: train_14
color_rgba:
- 0.742
- 0.855
- 0.306
- 1.0
split: train
params:
  height_m: 0.212317
  body_radius_m: 0.034175
  depth_ratio: 0.90996
  section_exponent: 3.207326
  taper: -0.101417
  waist: 0.082535
  shoulder_frac: 0.145345
  neck_radius_m: 0.016477
  neck_height_m: 0.04396
  head_height_m: 0.033125
  head_length_m: 0.076513
  head_width_m: 0.031183
  head_back_frac: 0.337365
  nozzle_length_m: 0.012736
  nozzle_radius_m: 0.004663
  trigger_length_m: 0.030676
  trigger_width_m: 0.017254
  trigger_angle_deg: 3.031979
  trigger_gap_m: 0.019569
  guard: false
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
