category: spray_bottle
mesh: mesh.obj
mass_kg: 0.2273
functional_point:
- 0.038357
- 0.0
- 0.138982
functional_axis:
- 0.997038
- 0.0
- -0.076906
name: train_11
color_rgba:
- 0.77
- 0.777
- 0.837
- 1.0
split: train
params:
  height_m: 0.184704
  body_radius_m: 0.037789
  depth_ratio: 0.966147
  section_exponent: 2.401963
  taper: -0.07881
  waist: 0.105726
  shoulder_frac: 0.216771
  neck_radius_m: 0.014227
  neck_height_m: 0.030249
  head_height_m: 0.025817
  head_length_m: 0.085424
  head_width_m: 0.032134
  head_back_frac: 0.308025
  nozzle_length_m: 0.00632
  nozzle_radius_m: 0.006403
  trigger_length_m: 0.041208
  trigger_width_m: 0.018189
  trigger_angle_deg: -4.410765
  trigger_gap_m: 0.017885
  guard: true
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
