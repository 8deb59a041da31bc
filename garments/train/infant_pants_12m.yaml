# Infant trousers, 12-18 months (size 86).
id: infant_pants_12m
type: infant_pants
measurements:
  waist_width_m: 0.23
  outseam_m: 0.50
  inseam_m: 0.31
desired: [left_waist, right_waist]
material: cotton corduroy
