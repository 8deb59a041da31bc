# Cargo shorts, size L.
id: shorts_l
type: pants
measurements:
  waist_width_m: 0.44
  outseam_m: 0.55
  inseam_m: 0.25
desired: [left_waist, right_waist]
material: cotton canvas
