# Infant jogging pants, 6-9 months (size 74).
id: infant_pants_6m
type: infant_pants
measurements:
  waist_width_m: 0.21
  outseam_m: 0.42
  inseam_m: 0.24
desired: [left_waist, right_waist]
material: cotton fleece
