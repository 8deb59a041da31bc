# Pencil skirt, size 36.
id: pencil_skirt
type: skirt
measurements:
  waist_width_m: 0.34
  hem_width_m: 0.44
  length_m: 0.60
desired: [left_waist, right_waist]
material: wool blend
