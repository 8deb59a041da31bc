# Men's cotton t-shirt, size M.
id: tshirt_m
type: short_sleeve_shirt
measurements:
  chest_width_m: 0.52
  body_length_m: 0.72
  sleeve_length_m: 0.20
desired: [left_shoulder, right_shoulder]
material: cotton jersey, 160 g/m²
