category: spray_bottle
mesh: mesh.obj
mass_kg: 0.1721
functional_point:
- 0.039902
- 0.0
- 0.236137
functional_axis:
- 0.999925
- 0.0
- 0.012225
name: val_04
color_rgba:
- 0.215
- 0.253
- 0.248
- 1.0
split: validation
params:
  height_m: 0.277464
  body_radius_m: 0.027602
  depth_ratio: 0.726769
  section_exponent: 3.603098
  taper: 0.04883
  waist: 0.023859
  shoulder_frac: 0.133829
  neck_radius_m: 0.0136
  neck_height_m: 0.034707
  head_height_m: 0.027876
  head_length_m: 0.089204
  head_width_m: 0.033104
  head_back_frac: 0.208607
  nozzle_length_m: 0.014755
  nozzle_radius_m: 0.005451
  trigger_length_m: 0.030003
  trigger_width_m: 0.012742
  trigger_angle_deg: 0.700447
  trigger_gap_m: 0.018101
  guard: false
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
