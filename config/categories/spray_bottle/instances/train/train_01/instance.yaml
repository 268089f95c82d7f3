category: spray_bottle
mesh: mesh.obj
mass_kg: 0.1917
functional_point:
- 0.03965
- 0.0
- 0.217624
functional_axis:
- 0.997105
- 0.0
- 0.076032
name: train_01
color_rgba:
- 0.599
- 0.664
- 0.519
- 1.0
split: train
params:
  height_m: 0.271065
  body_radius_m: 0.028073
  depth_ratio: 0.915208
  section_exponent: 2.661232
  taper: -0.059866
  waist: 0.013558
  shoulder_frac: 0.100647
  neck_radius_m: 0.01674
  neck_height_m: 0.041689
  head_height_m: 0.035622
  head_length_m: 0.08095
  head_width_m: 0.026569
  head_back_frac: 0.16029
  nozzle_length_m: 0.00987
  nozzle_radius_m: 0.004894
  trigger_length_m: 0.038517
  trigger_width_m: 0.021985
  trigger_angle_deg: 4.360508
  trigger_gap_m: 0.013311
  guard: true
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
