# Slim chinos, W30 L30.
id: chinos_30x30
type: pants
measurements:
  waist_width_m: 0.39
  outseam_m: 1.00
  inseam_m: 0.76
desired: [left_waist, right_waist]
material: cotton twill
