category: spray_bottle
mesh: mesh.obj
mass_kg: 0.2397
functional_point:
- 0.043273
- 0.0
- 0.183452
functional_axis:
- 0.959759
- 0.0
- 0.280825
name: train_07
color_rgba:
- 0.797
- 0.64
- 0.24
- 1.0
split: canonical
params:
  height_m: 0.227823
  body_radius_m: 0.038566
  depth_ratio: 0.796958
  section_exponent: 3.847284
  taper: -0.015908
  waist: 0.059224
  shoulder_frac: 0.170057
  neck_radius_m: 0.015506
  neck_height_m: 0.037053
  head_height_m: 0.02996
  head_length_m: 0.069537
  head_width_m: 0.033865
  head_back_frac: 0.275167
  nozzle_length_m: 0.014898
  nozzle_radius_m: 0.00472
  trigger_length_m: 0.035111
  trigger_width_m: 0.019189
  trigger_angle_deg: 16.30945
  trigger_gap_m: 0.014505
  guard: false
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
provenance:
  command: python -m sim.objects.generate
  seed: 2019
  instances:
  - train/train_00
  - train/train_01
  - train/train_02
  - train/train_03
  - train/train_04
  - train/train_05
  - train/train_06
  - train/train_07
  - train/train_08
  - train/train_09
  - train/train_10
  - train/train_11
  - train/train_12
  - train/train_13
  - train/train_14
  - train/train_15
