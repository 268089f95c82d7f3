category: spray_bottle
mesh: mesh.obj
mass_kg: 0.165
functional_point:
- 0.040604
- 0.0
- 0.161123
functional_axis:
- 0.998856
- 0.0
- 0.047813
name: val_00
color_rgba:
- 0.919
- 0.519
- 0.628
- 1.0
split: validation
params:
  height_m: 0.219542
  body_radius_m: 0.035524
  depth_ratio: 0.652572
  section_exponent: 3.916864
  taper: -0.03555
  waist: 0.104513
  shoulder_frac: 0.10526
  neck_radius_m: 0.013531
  neck_height_m: 0.043239
  head_height_m: 0.041018
  head_length_m: 0.089797
  head_width_m: 0.035804
  head_back_frac: 0.322138
  nozzle_length_m: 0.013493
  nozzle_radius_m: 0.005626
  trigger_length_m: 0.037482
  trigger_width_m: 0.021026
  trigger_angle_deg: 2.74051
  trigger_gap_m: 0.018092
  guard: true
source: python -m sim.objects.generate (sim.objects.spray_bottle, splits seeds fixed)
