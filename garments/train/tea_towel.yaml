# Linen tea towel.
id: tea_towel
type: towel
measurements:
  width_m: 0.45
  length_m: 0.70
desired: [top_left, top_right]
material: linen
