# Knee-length A-line skirt, size 38.
id: skirt_a_line
type: skirt
measurements:
  waist_width_m: 0.36
  hem_width_m: 0.56
  length_m: 0.55
desired: [left_waist, right_waist]
material: cotton twill
