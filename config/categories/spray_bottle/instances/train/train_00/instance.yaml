category: spray_bottle
mesh: mesh.obj
mass_kg: 0.1317
functional_point:
- 0.044547
- 0.0
- 0.110685
functional_axis:
- 0.944714
- 0.0
- 0.327896
name: train_00
color_rgba:
- 0.806
- 0.649
- 0.36
- 1.0
split: train
params:
  height_m: 0.163152
  body_radius_m: 0.033075
  depth_ratio: 0.769102
  section_exponent: 3.937479
  taper: -0.089961
  waist: 0.051688
  shoulder_frac: 0.14391
  neck_radius_m: 0.015259
  neck_height_m: 0.038733
  head_height_m: 0.033998
  head_length_m: 0.090817
  head_width_m: 0.033654
  head_back_frac: 0.227274
  nozzle_length_m: 0.012003
  nozzle_radius_m: 0.005658
  trigger_length_m: 0.043844
  trigger_width_m: 0.020496
  trigger_angle_deg: 19.141095
  trigger_gap_m: 0.013602
  guard: false
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
