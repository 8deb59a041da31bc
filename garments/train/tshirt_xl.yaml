# Men's t-shirt, size XL.
id: tshirt_xl
type: short_sleeve_shirt
measurements:
  chest_width_m: 0.61
  body_length_m: 0.78
  sleeve_length_m: 0.23
desired: [left_shoulder, right_shoulder]
material: cotton jersey
